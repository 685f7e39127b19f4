# How far `scripts/replay --stage full` lets a fresh server's decisions differ from the recorded
# ones (rules in city_rescue/decision_log.py). The full stage re-estimates every pose from the
# recorded tower detections with today's simple_localization: its poses differ from the recorded
# /simple_loc_bots by centimetres, degrees and tenths of a second, which moves the stuck timers and
# every command of the rescue loop. So only the decisions a user acts on are compared: which bot,
# which class, the trigger, the outcome (done / stopped) and the release.
commands: false              # command counts and values are not compared (the centre stage does)
event_time: 1.0              # s: start of a rescue (class, trigger) ...
# ... and its end within event_time plus half the recorded rescue: the replay is open-loop (the
# bot moves as the recorded agent drove it) and the faithful loop checks "in lane and aligned"
# once per 1.3 s cycle, so a bot that swings through the aligned band between two checks of one
# agent and on a check of the other ends the rescue cycles apart (wrong_heading.bag: 7.9 s
# recorded, 4.2 s replayed, its heading estimate swinging +-60 deg).
time_drift: 0.5
