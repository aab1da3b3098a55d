"""Recorder and replay of the AUV suite topics (rosbag2, MCAP storage)."""
