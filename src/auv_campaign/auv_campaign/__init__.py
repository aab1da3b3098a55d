"""auv_campaign: robustness campaigns on a batched closed loop."""
