"""auv_los_guidance."""
