"""Bag I/O: rosbag2-compatible MCAP writing, reading and background recording."""
