name: handling_v2_step_u10
description: 'Document 001 model 1, vehicle 2: 0.035 rad step steer at t = 1 s, u = 10 m/s'
# 8 s: the slowest mode of the linear bicycle of vehicle 2 (at 50 m/s) decays with
# 1/|Re(lambda)| = 0.20 s, so the last second (t = 7..8 s) is 30.0 time constants
# after the step: the transient is down to about exp(-30.0) of the steady yaw rate.
duration: 8.0
dt: 0.001
vehicle: handling_vehicle2_linear
parameters: {}
initial: {u: 10.0, v: 0.0, r: 0.0}
events:
  - {channel: steering_angle, type: step, time: 1.0, value: 0.035}
