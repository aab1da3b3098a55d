"""auv_sim_node."""
