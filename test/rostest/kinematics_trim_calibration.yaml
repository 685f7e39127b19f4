# Test calibration for kinematics.test: only trim, every other key falls back to the defaults.
trim: 0.1
