name: handling_v2_chirp_u50_lt
description: 'Document 001 model 3 (two tyres per axle, lateral load transfer),
  vehicle 2, u = 50 m/s: chirp steer 0.035 rad (the model-1 step angle as the "reasonable
  steer angle"), 0.1 to 2 Hz over t = 1..21 s; the sweep passes the 1 Hz the document uses
  and stays below its 3 Hz driver limit'
duration: 22.0
dt: 0.001
vehicle: handling_vehicle2_lt
parameters: {}
initial: {u: 50.0, v: 0.0, r: 0.0}
events:
  - {channel: steering_angle, type: chirp, start: 1.0, end: 21.0, amplitude: 0.035, f0: 0.1,
     f1: 2.0}
