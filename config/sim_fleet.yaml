# The simulated lab's fleet (a tag database, localization/tag_mapping): roof tag -> vehicle.
# Real labs name their robots and run both models; the simulator does too by default
# (demo.launch / sim_lab.launch tag_database:=, scripts/demo and scripts/scenarios):
# bot N of ~bots (1-40) carries tag 399 + N and is named here (number = tag - 399; bots
# 41-100 at the end carry tags 500-559 and give their number); its model
# gives the roof tag's mount (bot_pose.MOUNTS: DB21 8.4 cm behind the wheel axis at
# 0.12 m, DB19 0.8 cm ahead at 0.13 m), which the simulated towers see and the
# localization assumes. tag_database:=.../config/tag_mapping.yaml restores autobotNN with the DB19
# mount (roslaunch drops an empty tag_database:="").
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
# Bots 41-100 (a city of 100 bots): Duckietown's autobot tags end at 439, so a larger lab's
# database gives its robots other tags (here 500-559) with their numbers.
500: {name: aylesbury, number: 41, model: DB21}
501: {name: cayuga, number: 42, model: DB21}
502: {name: rouen, number: 43, model: DB19}
503: {name: khaki, number: 44, model: DB21}
504: {name: runner, number: 45, model: DB21}
505: {name: crested, number: 46, model: DB19}
506: {name: magpie, number: 47, model: DB21}
507: {name: ancona, number: 48, model: DB21}
508: {name: saxony, number: 49, model: DB19}
509: {name: appleyard, number: 50, model: DB21}
510: {name: orpington, number: 51, model: DB21}
511: {name: campbell, number: 52, model: DB19}
512: {name: swedish, number: 53, model: DB21}
513: {name: bali, number: 54, model: DB21}
514: {name: hookbill, number: 55, model: DB19}
515: {name: shelduck, number: 56, model: DB21}
516: {name: baikal, number: 57, model: DB21}
517: {name: falcated, number: 58, model: DB19}
518: {name: spotbill, number: 59, model: DB21}
519: {name: blackduck, number: 60, model: DB21}
520: {name: mottled, number: 61, model: DB19}
521: {name: laysan, number: 62, model: DB21}
522: {name: koloa, number: 63, model: DB21}
523: {name: meller, number: 64, model: DB19}
524: {name: bronzewing, number: 65, model: DB21}
525: {name: ringteal, number: 66, model: DB21}
526: {name: marbled, number: 67, model: DB19}
527: {name: steamer, number: 68, model: DB21}
528: {name: musk, number: 69, model: DB21}
529: {name: pinkear, number: 70, model: DB19}
530: {name: hottentot, number: 71, model: DB21}
531: {name: silverteal, number: 72, model: DB21}
532: {name: cinnamon, number: 73, model: DB19}
533: {name: sharpwing, number: 74, model: DB21}
534: {name: speckled, number: 75, model: DB21}
535: {name: andean, number: 76, model: DB19}
536: {name: puna, number: 77, model: DB21}
537: {name: freckled, number: 78, model: DB21}
538: {name: salvadori, number: 79, model: DB19}
539: {name: hartlaub, number: 80, model: DB21}
540: {name: comb, number: 81, model: DB21}
541: {name: knob, number: 82, model: DB19}
542: {name: pygmy, number: 83, model: DB21}
543: {name: cotton, number: 84, model: DB21}
544: {name: nene, number: 85, model: DB19}
545: {name: lakeduck, number: 86, model: DB21}
546: {name: pondduck, number: 87, model: DB21}
547: {name: riverduck, number: 88, model: DB19}
548: {name: marshduck, number: 89, model: DB21}
549: {name: bayduck, number: 90, model: DB21}
550: {name: reedduck, number: 91, model: DB19}
551: {name: fenduck, number: 92, model: DB21}
552: {name: mereduck, number: 93, model: DB21}
553: {name: brookduck, number: 94, model: DB19}
554: {name: creekduck, number: 95, model: DB21}
555: {name: lagoon, number: 96, model: DB21}
556: {name: estuary, number: 97, model: DB19}
557: {name: delta, number: 98, model: DB21}
558: {name: sandbar, number: 99, model: DB21}
559: {name: canard, number: 100, model: DB19}
