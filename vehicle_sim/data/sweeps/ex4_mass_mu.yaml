# Exercise 4's step steer (0.02 rad at 1 s, 20 m/s) on three masses and two front frictions,
# each at four speeds drawn uniformly from 15-25 m/s: 24 cases (docs/guide/sweep.md).
scenario: ex4_step_steer_small
grid:
  chassis.mass: [1100.0, 1300.0, 1500.0]
  front_tyre.brush.mu: [0.8, 1.0]
samples:
  n: 4
  seed: 1
  initial.u: {uniform: [15.0, 25.0]}
