"""The ISO 3888-2 sweep's drivers and defaults (:mod:`.dlc_sweep`), in a module of no imports:
the CLI's parser takes them without loading the runner or the tracks."""

DLC_SCENARIO = 'iso3888_double_lane_change'
DRIVERS = ('pursuit', 'preview')
DLC_VEHICLES = ('ex4_car', 'handling_vehicle1', 'handling_vehicle2')
