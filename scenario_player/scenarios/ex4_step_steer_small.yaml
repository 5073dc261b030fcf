name: ex4_step_steer_small
description: 'Exercise 4 b): step steer 0.02 rad at t = 1 s, 20 m/s'
duration: 10.0
dt: 0.001
vehicle: ex4_car
parameters: {}
initial: {u: 20.0, v: 0.0, r: 0.0}
events:
  - {channel: steering_angle, type: step, time: 1.0, value: 0.02}
