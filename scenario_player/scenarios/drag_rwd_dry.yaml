name: drag_rwd_dry
description: 'Document 002 Task 3B drag race, RWD, dry asphalt
  (D = 1.0, C = 1.45, E = -4.0): 2000 N m wheel torque step at t = 0 from u = 0.1 m/s'
# 2000 N m at the wheels: about 250 N m engine torque x 8.9 overall ratio (between 1st and
# 2nd gear) x 0.9 efficiency, held constant (no gear change); assumed. 40 s: the slowest
# run (RWD on ice) passes 100 m at about 28 s.
duration: 40.0
dt: 0.001
vehicle: drag_race_car
parameters:
  chassis.drive_split_front: 0.0
  front_tyre.magic_formula.surface.name: dry_asphalt
  front_tyre.magic_formula.surface.d: 1.0
  front_tyre.magic_formula.surface.c: 1.45
  front_tyre.magic_formula.surface.e: -4.0
  rear_tyre.magic_formula.surface.name: dry_asphalt
  rear_tyre.magic_formula.surface.d: 1.0
  rear_tyre.magic_formula.surface.c: 1.45
  rear_tyre.magic_formula.surface.e: -4.0
initial: {u: 0.1, v: 0.0, r: 0.0}
events:
  - {channel: drive_torque, type: step, time: 0.0, value: 2000.0}
