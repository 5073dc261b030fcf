name: iso3888_double_lane_change
description: 'ISO 3888-2 double lane change (obstacle avoidance), Exercise 4 car, 65 km/h entry, throttle released at section 1, pure pursuit on the optimal line + PI speed control'
# The car starts on the entry lane's centreline 30 m before section 1 at the entry speed; the
# track (61 m, cone lanes for a vehicle width of 1.8 m = the track 1.6 m + 0.2 m, assumed for
# the exercise car) ends at x = 91 m, 5.0 s in; 30 m run-out. The path follower tracks the
# optimal line (least curvature with the body 0.1 m inside the cones, tracks/corridor.py).
# The speed controller holds 65 km/h up to section 1 and then releases the throttle (coasting,
# as the standard's driver). The car passes up to 70 km/h (`vehicle-sim dlc-sweep`); from
# 75 km/h on it hits the cones.
duration: 6.7
dt: 0.001
vehicle: ex4_car
initial: {u: 18.0555555556, v: 0.0, r: 0.0}
control_period: 10     # 100 Hz
control_delay: 10      # one period of computation delay
controllers:
  - type: path_follower
    path: {type: iso3888_2, vehicle_width: 1.8, start: 30.0, line: optimal, margin: 0.1}
    preview_time: 0.0    # [s] a fixed lookahead: a line at the cones needs tracking, not cutting
    min_lookahead: 3.0   # [m]
    prediction_time: 0.1 # [s] steer from the pose 0.1 s ahead: the car's lag compensated
  - type: speed
    target_speed: 18.0555555556   # 65 km/h
    release_x: 30.0      # [m] throttle off on entering section 1 (ISO 3888-2 procedure)
    kp: 1000.0           # [N m / (m/s)]: 0.45 s time constant for m r = 450 kg m
    ki: 300.0            # [N m / m]
    max_drive_torque: 4000.0
    max_brake_torque: 8000.0
