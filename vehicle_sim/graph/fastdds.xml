<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the vehicle_sim graph (loaded through FASTRTPS_DEFAULT_PROFILES_FILE
  unless the user points that variable elsewhere; see vehicle_sim/dds.py).

  heartbeatPeriod: a reliable sample that a reader's shared-memory port drops under a burst (a
  recorder that is briefly starved of CPU) is only resent after the writer's next heartbeat.
  Fast DDS's default heartbeat period is 3 s, which stalled flow-controlled recordings for 3 or
  6 s; at 50 ms the stall is at most 50 ms.

  disable_heartbeat_piggyback: a writer whose history is full (every graph writer after DEPTH
  samples: KEEP_LAST 1000) otherwise appends a heartbeat to every sample, and every matched
  reader answers each one with an ACKNACK: one extra message and wake-up per sample and
  reader, about 10 % of a lockstep step and 20 % of one with the recorder. The 50 ms periodic
  heartbeat still drives acknowledgement and repair.

  nackSupressionDuration: 10 ms (Fast DDS's default 0). With 0 every sample sent to a remote
  reliable reader schedules an event on the writer's event thread at once (the sample turns
  from underway to unacknowledged); at 10 ms they are handled in batches. A recorder's reader
  of the tyres' 4 per-step topics cost the tyres' event threads +62 us a step with 0 and +8
  with 10 ms (docs/BENCHMARKS.md, the per-thread account). A NACK for a sample sent less than
  10 ms before is ignored; repair still follows the next heartbeat (50 ms), as before.

  Nothing else is changed: the QoS comes from the nodes (vehicle_sim.qos).
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="vehicle_sim_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>50000000</nanosec>
      </heartbeatPeriod>
      <nackSupressionDuration>
        <sec>0</sec>
        <nanosec>10000000</nanosec>
      </nackSupressionDuration>
    </times>
    <qos>
      <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
    </qos>
  </data_writer>
</profiles>
