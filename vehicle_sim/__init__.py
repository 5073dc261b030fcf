"""Live ROS 2 vehicle-dynamics simulation (physics core, nodes, recorder, analysis)."""

__version__ = '0.1.0'
