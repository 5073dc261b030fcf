<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the vehicle_sim graph (loaded through FASTRTPS_DEFAULT_PROFILES_FILE
  unless the user points that variable elsewhere; see vehicle_sim/graph/dds.py).

  heartbeatPeriod: a reliable sample that a reader's shared-memory port drops under a burst (a
  recorder that is briefly starved of CPU) is only resent after the writer's next heartbeat.
  Fast DDS's default heartbeat period is 3 s, which stalled flow-controlled recordings for 3 or
  6 s; at 50 ms the stall is at most 50 ms.

  disable_heartbeat_piggyback: a writer whose history is full (every graph writer after DEPTH
  samples: KEEP_LAST 1000) otherwise appends a heartbeat to every sample, and every matched
  reader answers each one with an ACKNACK: one extra message and wake-up per sample and
  reader, about 10 % of a lockstep step and 20 % of one with the recorder. The 50 ms periodic
  heartbeat still drives acknowledgement and repair.

  publishMode: every writer publishes synchronously (in the calling thread, rmw_fastrtps'
  default), stated here because the nodes run with RMW_FASTRTPS_PUBLICATION_MODE=AUTO (set by
  vehicle_sim/graph/dds.py), which lets this file choose. The one exception is the chassis'
  control-tick writer (/vehicle/odometry/control_tick, the profile named after the topic, which
  rmw_fastrtps looks up by the topic's name): a tick wakes every synchronous controller process
  that sleeps on it, 120-370 us on the publishing thread here, and the chassis' thread is the
  lockstep's critical path. Asynchronously, Fast DDS's own thread sends it while the chassis
  waits for the tyres. Its other settings repeat the default profile's (profiles do not
  inherit; test/graph/test_dds.py checks that they agree).

  Nothing else is changed: the QoS comes from the nodes (vehicle_sim.qos).
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="vehicle_sim_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>50000000</nanosec>
      </heartbeatPeriod>
    </times>
    <qos>
      <publishMode>
        <kind>SYNCHRONOUS</kind>
      </publishMode>
      <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
    </qos>
  </data_writer>
  <data_writer profile_name="/vehicle/odometry/control_tick">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>50000000</nanosec>
      </heartbeatPeriod>
    </times>
    <qos>
      <publishMode>
        <kind>ASYNCHRONOUS</kind>
      </publishMode>
      <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
    </qos>
  </data_writer>
</profiles>
