"""The Duckiebot's body (docs/interfaces.md section 7), defined once for the simulator, the camera
renderer, scoring and the rviz view."""
BOT_LENGTH = 0.18               # m, footprint along the heading (roof plate)
BOT_WIDTH = 0.15                # m, footprint across
BOT_HEIGHT = 0.05               # m, the box drawn in rviz
BOX_CENTRE_BEHIND_AXIS = 0.024  # m, footprint centre behind the wheel axis
