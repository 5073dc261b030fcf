"""Reference paths and test tracks, pure geometry in the ``odom`` frame (x, y [m]): polylines and
their queries (:mod:`.path`), the smoothest line through a corridor of cone gates
(:mod:`.corridor`) and the ISO 3888-2 double lane change track (:mod:`.iso3888`). The
controllers follow them (:mod:`vehicle_sim.control`), the manoeuvre analysis measures against
them (:mod:`vehicle_sim.manoeuvres`).
"""
