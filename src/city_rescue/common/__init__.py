"""Shared by every part: angles, pose maths, names, parameter checks, watchtowers, the city map."""
