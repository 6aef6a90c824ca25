<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS (rclpy's RMW) profile for multibot, loopback only (the default; env.sh selects it
     when ROS_AUTOMATIC_DISCOVERY_RANGE is LOCALHOST or unset).
     Why (README "DDS performance"): RustDDS sends a large sample as a burst of UDP datagrams;
     with the kernel's default 208 KB socket receive buffer the burst of a 160 KB-1 MB map
     overflows Fast DDS's receive socket (RcvbufErrors), the lost fragments wait for RustDDS's
     next heartbeat (~1 s), and most maps arrive late or not at all. A 4 MB buffer (the
     machine's net.core.rmem_max) holds a whole 1 MB map; UDP only on 127.0.0.1 keeps the
     traffic on loopback (RustDDS sizes datagrams to a same-host reader by the loopback MTU,
     64 KB, whatever it advertises; on a stock kernel RustDDS's flow control keeps bursts
     within the 212992 bytes the buffer is then capped at: docs/dds.md).
     Shared memory stays on for rclpy-to-rclpy traffic. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>multibot_udp_loopback</transport_id>
      <type>UDPv4</type>
      <sendBufferSize>4194304</sendBufferSize>
      <receiveBufferSize>4194304</receiveBufferSize>
      <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>multibot_shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="multibot_loopback" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>multibot_shm</transport_id>
        <transport_id>multibot_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <!-- Reliable readers answer a writer's heartbeat at once instead of after Fast DDS's 5 ms
       default: the simulator's lock-step mode (real_time_factor 0) waits for every reliable
       subscriber's acknowledgement after each step, so this delay bounds its speed. -->
  <data_reader profile_name="multibot_reader" is_default_profile="true">
    <times>
      <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
    </times>
  </data_reader>
</profiles>
