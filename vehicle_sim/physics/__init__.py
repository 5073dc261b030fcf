"""Pure, ROS-free vehicle dynamics: tyre models, chassis models and the lockstep step functions.

Axes are ISO 8855 / REP-103: x forward, y left, z up; positive steer turns left. SI units.
"""
