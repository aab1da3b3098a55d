"""Shared, ROS-free pieces of the AUV suite: parameter schema, vehicle model types."""
