"""vehicle_sim.cli."""
