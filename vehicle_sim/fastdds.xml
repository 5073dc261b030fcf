<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the vehicle_sim graph (loaded through FASTRTPS_DEFAULT_PROFILES_FILE
  unless the user points that variable elsewhere; see vehicle_sim/dds.py).

  A reliable sample that a reader's shared-memory port drops under a burst (a recorder that is
  briefly starved of CPU) is only resent after the writer's next heartbeat. Fast DDS's default
  heartbeat period is 3 s, which stalled flow-controlled recordings for 3 or 6 s; at 50 ms the
  stall is at most 50 ms. Nothing else is changed: the QoS comes from the nodes (vehicle_sim.qos).
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="vehicle_sim_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>50000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
