# Example per-robot kinematics calibration, in the format of a Duckiebot's
# /data/config/calibrations/kinematics/<veh>.yaml. Copy it to <veh>.yaml and change gain / trim
# after the wheel calibration; keys left out fall back to config/kinematics.yaml.
calibration_time: "2019-12-01-00-00-00"
gain: 1.0
trim: 0.0
