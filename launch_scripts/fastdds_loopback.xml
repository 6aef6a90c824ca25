<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS (rclpy's RMW) profile for multibot, loopback only (the default; env.sh selects it
     when ROS_AUTOMATIC_DISCOVERY_RANGE is LOCALHOST or unset).
     The UDP transport below is whitelisted to 127.0.0.1, so rclpy's receive sockets bind
     127.0.0.1 only (tests/test_isolation.py), and asks for 4 MB buffers (the kernel caps them
     at net.core.rmem_max; RustDDS's flow control keeps its bursts within a stock 212992).
     A known cost, kept for that binding: with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST,
     rmw_fastrtps (Jazzy) appends its own shared-memory and UDPv4 transports to these, and the
     second UDPv4 transport (not whitelisted; its sockets cannot bind the ports ours holds)
     still sends: every datagram rclpy sends over UDP leaves twice, once from each transport
     (tcpdump: each 64 KB fragment from two source ports). Behind a stock receive buffer, a 1 MB
     map from rclpy to a Rust node takes about 20 ms instead of 8 without this transport; but
     without it rclpy binds 0.0.0.0 and answers participants on any interface (docs/dds.md).
     Shared memory carries rclpy-to-rclpy data. -->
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
