"""Watchtower cameras: rendering, the AprilTag pipeline, tag PnP, ground-tag calibration."""
