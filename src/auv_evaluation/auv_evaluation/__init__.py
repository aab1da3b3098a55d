"""auv_evaluation."""
