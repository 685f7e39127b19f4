"""Monitoring: rviz markers, map pictures, screenshots, status table, record/replay planning, decision log."""
