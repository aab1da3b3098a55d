"""auv_fsmc_controller."""
