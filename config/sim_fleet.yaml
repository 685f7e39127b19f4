# The simulated lab's fleet (a tag database, localization/tag_mapping): roof tag -> vehicle.
# Real labs name their robots and run both models; the simulator does too by default
# (demo.launch / sim_lab.launch tag_database:=, scripts/demo and scripts/scenarios):
# bot N of ~bots carries tag 399 + N and is named here (number = tag - 399); its model
# gives the roof tag's mount (bot_pose.MOUNTS: DB21 8.4 cm behind the wheel axis at
# 0.12 m, DB19 0.8 cm ahead at 0.13 m), which the simulated towers see and the
# localization assumes. tag_database:="" restores autobotNN with the DB19 mount.
# The first 12 names are sim_lab.launch's default `names` (bot_side nodes), in order.
400: {name: bwstod, model: DB21}
401: {name: duckie12, model: DB21}
402: {name: quackers, model: DB19}
403: {name: mallard, model: DB21}
404: {name: pekin, model: DB21}
405: {name: teal, model: DB19}
406: {name: wigeon, model: DB21}
407: {name: gadwall, model: DB21}
408: {name: eider, model: DB19}
409: {name: scoter, model: DB21}
410: {name: pintail, model: DB21}
411: {name: smew, model: DB19}
412: {name: garganey, model: DB21}
413: {name: muscovy, model: DB21}
414: {name: duckie07, model: DB19}
415: {name: ruddy, model: DB21}
416: {name: whistler, model: DB21}
417: {name: harlequin, model: DB19}
418: {name: longtail, model: DB21}
419: {name: mandarin, model: DB21}
420: {name: scaup, model: DB19}
421: {name: pochard, model: DB21}
422: {name: tufted, model: DB21}
423: {name: dabbler, model: DB19}
424: {name: drake, model: DB21}
425: {name: duckling, model: DB21}
426: {name: waddle, model: DB19}
427: {name: paddle, model: DB21}
428: {name: puddle, model: DB21}
429: {name: quacky, model: DB19}
430: {name: feathers, model: DB21}
431: {name: bufflehd, model: DB21}
432: {name: goldeneye, model: DB19}
433: {name: shoveler, model: DB21}
434: {name: redhead, model: DB21}
435: {name: canvasbk, model: DB19}
436: {name: merganser, model: DB21}
437: {name: sheldrake, model: DB21}
438: {name: torrent, model: DB19}
439: {name: brant, model: DB21}
