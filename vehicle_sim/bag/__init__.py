"""vehicle_sim.bag."""
