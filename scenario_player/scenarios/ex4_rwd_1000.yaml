name: ex4_rwd_1000
description: 'Exercise 4 d): 0.02 rad step at 1 s, RWD 1000 N m drive step at 5 s'
duration: 10.0
dt: 0.001
vehicle: ex4_car
parameters: {chassis.drive_split_front: 0.0}
initial: {u: 20.0, v: 0.0, r: 0.0}
events:
  - {channel: steering_angle, type: step, time: 1.0, value: 0.02}
  - {channel: drive_torque, type: step, time: 5.0, value: 1000.0}
