"""vehicle_sim.bag."""

# Subdirectory of a bag directory with the logs of the nodes that recorded it (vehicle-sim run
# and live put them there); the bag writer does not count it as bag content.
NODE_LOG_DIR = 'log'
