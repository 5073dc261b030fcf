name: ex4_braking
description: 'Exercise 4 c): 0.02 rad step at 1 s, 1500 N m brake step at 5 s (75 % front)'
duration: 10.0
dt: 0.001
vehicle: ex4_car
parameters: {chassis.brake_bias_front: 0.75}
initial: {u: 20.0, v: 0.0, r: 0.0}
events:
  - {channel: steering_angle, type: step, time: 1.0, value: 0.02}
  - {channel: brake_torque, type: step, time: 5.0, value: 1500.0}
