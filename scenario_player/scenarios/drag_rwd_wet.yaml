name: drag_rwd_wet
description: 'Document 002 Task 3B drag race, RWD, wet asphalt
  (D = 0.6, C = 1.35, E = -0.2): 2000 N m wheel torque step at t = 0 from u = 0.1 m/s'
# 2000 N m at the wheels: about 250 N m engine torque x 8.9 overall ratio (between 1st and
# 2nd gear) x 0.9 efficiency, held constant (no gear change); assumed. 40 s: the slowest
# run (RWD on ice) passes 100 m at about 28 s.
duration: 40.0
dt: 0.001
vehicle: drag_race_car
parameters:
  chassis.drive_split_front: 0.0
  front_tyre.magic_formula.surface.name: wet_asphalt
  front_tyre.magic_formula.surface.d: 0.6
  front_tyre.magic_formula.surface.c: 1.35
  front_tyre.magic_formula.surface.e: -0.2
  rear_tyre.magic_formula.surface.name: wet_asphalt
  rear_tyre.magic_formula.surface.d: 0.6
  rear_tyre.magic_formula.surface.c: 1.35
  rear_tyre.magic_formula.surface.e: -0.2
initial: {u: 0.1, v: 0.0, r: 0.0}
events:
  - {channel: drive_torque, type: step, time: 0.0, value: 2000.0}
