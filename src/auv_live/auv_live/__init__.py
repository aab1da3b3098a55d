"""Live view of the suite: a Foxglove WebSocket bridge and the scene topics for viewers."""
