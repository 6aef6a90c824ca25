<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS (rclpy's RMW) profile for multibot, loopback only (the default; env.sh selects it
     when ROS_AUTOMATIC_DISCOVERY_RANGE is LOCALHOST or unset).
     No transports here, on purpose: with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, rmw_fastrtps
     (Jazzy) turns Fast DDS's builtin transports off and appends its own shared-memory and UDPv4
     transports to whatever the profile lists. A UDPv4 transport here (this file had one, with
     4 MB buffers, until 2026-12-25) made two: every datagram rclpy sent left twice, once from
     each transport's socket (tcpdump: each 64 KB fragment from two source ports), which doubled
     what a receiver behind a stock 212992-byte buffer had to take in: a 1 MB map from rclpy to
     a Rust node took 20 ms instead of 8 (docs/dds.md). rclpy's UDP sockets therefore have the
     kernel's default buffer size (net.core.rmem_default, 212992 on most machines); RustDDS's
     flow control keeps its bursts within that. Shared memory carries rclpy-to-rclpy data. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <!-- Reliable readers answer a writer's heartbeat at once instead of after Fast DDS's 5 ms
       default: the simulator's lock-step mode (real_time_factor 0) waits for every reliable
       subscriber's acknowledgement after each step, so this delay bounds its speed. -->
  <data_reader profile_name="multibot_reader" is_default_profile="true">
    <times>
      <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
    </times>
  </data_reader>
</profiles>
