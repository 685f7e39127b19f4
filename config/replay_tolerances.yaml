# How far scripts/replay lets a fresh server's decisions differ from the recorded ones
# (rules in city_rescue/decision_log.py). The replayed server sees the recorded poses
# open-loop on the replayed clock: the same decisions up to timer jitter.
event_time: 1.0              # s: start of a rescue (class, trigger); outcome and release too ...
time_drift: 0.05             # ... plus this fraction of the rescue's duration
command_v: 0.05              # m/s between commands of the same rank in a rescue
# omega = kP * (c1 * d + c2 * phi): 1 cm of lateral error is 0.3 rad/s, and a bot reversing
# at 0.3 m/s moves 1.5 cm in one 50 ms timer tick, so open-loop replays of a moving bot
# sample poses that differ by that much.
command_omega: 1.0           # rad/s between commands of the same rank in a rescue ...
command_omega_rel: 0.25      # ... plus this fraction of the recorded |omega|
command_count_abs: 2         # driving and stop commands per rescue may differ by this many ...
command_count_rel: 0.25      # ... or by this fraction of the recorded count, if larger
command_match_fraction: 0.8  # of the recorded driving commands must agree
commands: true               # compare the commands (false: the decisions only, see replay_tolerances_full.yaml)
