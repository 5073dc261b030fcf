"""vehicle_sim.nodes."""
