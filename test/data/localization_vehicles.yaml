# Tag database of the localization_vehicles rostest: a named DB21 (tag 8.4 cm behind the
# wheel axis) and a 2019-numbered bot.
401: {name: bwstod, model: DB21}
425: 26
