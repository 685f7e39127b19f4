"""Lab server: bot poses from watchtower tag detections (tag database, mounts, fusion, offsets)."""
