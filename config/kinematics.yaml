# kinematics_node defaults (docs/interfaces.md section 5, dt-car-interface 2019). A per-robot
# calibration file (param ~calibration_file, set by launch/duckiebot.launch) overrides any of
# these keys; keys it leaves out keep the values below.
gain: 1.0
trim: 0.0
baseline: 0.1      # m, distance between the wheels
radius: 0.0318     # m, wheel radius
k: 27.0            # rad/s of a wheel at duty 1 and gain 1
limit: 1.0         # duty-cycle saturation
v_max: 1.0         # m/s, car command clamp
omega_max: 8.0     # rad/s, car command clamp
