"""Simulated lab (ROS-free core): lane graph, bot physics, lane following, intersections, faults."""
