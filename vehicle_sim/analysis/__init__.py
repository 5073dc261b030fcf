"""vehicle_sim.analysis."""
