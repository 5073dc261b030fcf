"""The Foxglove bridge's address and rate defaults (:mod:`.channels`), in a module of no
imports: the CLI's parser takes them without loading the graph's tables."""

HOST = '127.0.0.1'  # the server's only interface: the viewer runs on this machine
DEFAULT_PORT = 8765  # Foxglove's default
DEFAULT_RATE_HZ = 50.0  # most messages forwarded per topic and wall second
