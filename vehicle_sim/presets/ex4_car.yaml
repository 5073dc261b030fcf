# Exercise 4 car (document 000): nonlinear single track, brush tyres, longitudinal load transfer.
# One tyre per axle carries the whole axle load, as in the exercise.
/**:
  ros__parameters:
    chassis:
      model: single_track
      mass: 1500.0          # m [kg]
      izz: 2700.0           # I_zz [kg m^2]
      a: 1.5                # CG to front axle [m] (wheelbase l = 3.0 m)
      b: 1.5                # CG to rear axle [m]
      h: 0.6                # CG height [m]
      longitudinal_load_transfer: true
      drive_split_front: 0.0
      brake_bias_front: 0.75
    front_tyre:
      model: brush
      tyres: 1
      inertia: 2.0          # I_p [kg m^2]
      brush: {radius: 0.3, c_z: 250000.0, c_p: 9.0e+6, mu: 1.2}
    rear_tyre:
      model: brush
      tyres: 1
      inertia: 2.0
      brush: {radius: 0.3, c_z: 250000.0, c_p: 9.0e+6, mu: 1.2}
