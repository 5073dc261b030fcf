# Document 002 drag-race car (Task 3B, 100 m from 0.1 m/s). The document's Saab 9-3 datasheet is
# not reproduced, so every vehicle value below is an assumed one for a plausible front-engined
# mid-size saloon (about 60 % of the weight on the front axle). Magic Formula tyres with
# document 002's dry-asphalt D, C, E; scenarios switch the surface by dotted overrides of
# {front,rear}_tyre.magic_formula.surface.{name,d,c,e}.
/**:
  ros__parameters:
    chassis:
      model: single_track
      mass: 1500.0            # m [kg]  # assumed (mid-size saloon with driver)
      izz: 2500.0             # yaw inertia [kg m^2]  # assumed (unused: straight line)
      a: 1.07                 # CG to front axle [m]  # assumed (L = 2.675 m, 60 % front load)
      b: 1.605                # CG to rear axle [m]  # assumed
      h: 0.55                 # CG height [m]  # assumed
      track: 1.52             # [m]  # assumed (unused: no lateral load transfer)
      g: 9.81
      constant_speed: false
      longitudinal_load_transfer: true   # document 002 eq. (2), (3): m a h and F_air h_air
      lateral_load_transfer: false
      drive_split_front: 1.0  # FWD by default; the scenarios set 1.0 / 0.0
      brake_bias_front: 0.7   # assumed (unused: no braking)
      drag_coefficient: 0.396  # 0.5 rho Cd A = 0.5 * 1.2 * 0.30 * 2.2 m^2 [kg/m]  # assumed
      h_air: 0.6              # height of the drag force [m]  # assumed
      grade: 0.0              # plain ground, as in document 002's drag race
    front_tyre:
      model: magic_formula
      tyres: 1
      inertia: 2.0            # axle spin inertia I_p [kg m^2]  # assumed (2 wheels x 1.0)
      # e = f_r R = 0.012 * 0.31 m: resisting torque F_z e (document 002 eq. (4))  # assumed
      rolling_resistance_offset: 0.0037
      magic_formula:
        radius: 0.31          # [m]  # assumed (205/55 R16, loaded)
        surface: {name: dry_asphalt, d: 1.0, c: 1.45, e: -4.0}  # document 002 dry asphalt
        cornering_stiffness_per_load: 15.0  # [1/rad]  # assumed (package default)
    rear_tyre:
      model: magic_formula
      tyres: 1
      inertia: 2.0            # [kg m^2]  # assumed (2 wheels x 1.0)
      rolling_resistance_offset: 0.0037  # [m]  # assumed
      magic_formula:
        radius: 0.31          # [m]  # assumed
        surface: {name: dry_asphalt, d: 1.0, c: 1.45, e: -4.0}  # document 002 dry asphalt
        cornering_stiffness_per_load: 15.0  # [1/rad]  # assumed
