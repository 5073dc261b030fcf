# Document 001 model 1, vehicle 2: linear 2-DOF bicycle at constant speed, linear
# axle tyres with c_alpha = Cf / Cr (values = vehicle_sim.physics.linear_bicycle.VEHICLE_2).
/**:
  ros__parameters:
    chassis:
      model: linear
      mass: 1150.0          # m [kg] (document 001 table; = linear_bicycle.VEHICLE_2)
      izz: 1200.0           # yaw inertia I [kg m^2]
      a: 1.05               # CG to front axle [m]
      b: 1.15               # CG to rear axle [m] (L = 2.20 m)
      h: 0.5                # CG height [m] (document 001 table)
      track: 2.0            # track width [m]
      g: 9.81
      constant_speed: true    # document 001 runs every model at constant forward speed
      # Static axle loads as in document 001 (no pitch transfer in any of its three models).
      longitudinal_load_transfer: false
      lateral_load_transfer: false
      drive_split_front: 0.0
      drag_coefficient: 0.0
    front_tyre:
      model: linear
      tyres: 1
      inertia: 2.0            # axle spin inertia [kg m^2]  # assumed (unused: kappa stays 0)
      linear:
        c_alpha: 120000.0      # axle cornering stiffness Cf [N/rad] (document 001)
        # Document 001 gives no longitudinal stiffness. Document 002's zero-slip slope
        # 100 atan(K) = 5.2314 per unit slip times the static axle load. Irrelevant here: the
        # linear chassis runs the wheels at vx = u with no torque, so kappa stays 0.
        c_kappa: 30849.2
        radius: 0.3           # [m]  # assumed (document 001 gives none; unused here)
        mu: 0.0               # no saturation: model 1 is linear
    rear_tyre:
      model: linear
      tyres: 1
      inertia: 2.0            # axle spin inertia [kg m^2]  # assumed (unused: kappa stays 0)
      linear:
        c_alpha: 140000.0      # axle cornering stiffness Cr [N/rad] (document 001)
        # Document 001 gives no longitudinal stiffness. Document 002's zero-slip slope
        # 100 atan(K) = 5.2314 per unit slip times the static axle load. Irrelevant here: the
        # linear chassis runs the wheels at vx = u with no torque, so kappa stays 0.
        c_kappa: 28166.7
        radius: 0.3           # [m]  # assumed (document 001 gives none; unused here)
        mu: 0.0               # no saturation: model 1 is linear
