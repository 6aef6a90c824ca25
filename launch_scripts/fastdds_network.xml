<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS (rclpy's RMW) profile for multibot on real networks: env.sh selects it when the
     user opts in with ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET or SYSTEM_DEFAULT. Same 4 MB socket
     buffers as fastdds_loopback.xml (see there and README "DDS performance"), every interface. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>multibot_udp</transport_id>
      <type>UDPv4</type>
      <sendBufferSize>4194304</sendBufferSize>
      <receiveBufferSize>4194304</receiveBufferSize>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>multibot_shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="multibot_network" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>multibot_shm</transport_id>
        <transport_id>multibot_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <!-- As in fastdds_loopback.xml: answer heartbeats at once (simulator lock-step). -->
  <data_reader profile_name="multibot_reader" is_default_profile="true">
    <times>
      <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
    </times>
  </data_reader>
</profiles>
