"""On each Duckiebot: FSM engine, car_cmd_switch, kinematics, the two-master bridge."""
