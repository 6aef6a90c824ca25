# Source me: the venv (rclpy, our interface packages) and loopback-only DDS defaults.
# shellcheck shell=bash
_mb_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# A sourced /opt/ros would shadow the venv's wheels: take it out first.
# shellcheck disable=SC1091
. "$_mb_root/launch_scripts/ros_env_clean.sh"
# shellcheck disable=SC1091
. "$_mb_root/.venv/bin/activate"
export MULTIBOT_ROOT="$_mb_root"
export PATH="$_mb_root/launch_scripts/bin:$_mb_root/target/release:$PATH"
export RMW_IMPLEMENTATION=${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}
# DDS stays on this machine unless the user opts in (rclpy side; the Rust nodes read it too).
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-0}
# Fast DDS socket buffers and transports for large messages (docs/dds.md).
case "$ROS_AUTOMATIC_DISCOVERY_RANGE" in
  SUBNET|SYSTEM_DEFAULT) _mb_profile=fastdds_network.xml ;;
  *) _mb_profile=fastdds_loopback.xml ;;
esac
export FASTRTPS_DEFAULT_PROFILES_FILE=${FASTRTPS_DEFAULT_PROFILES_FILE:-$_mb_root/launch_scripts/$_mb_profile}
unset _mb_profile
unset _mb_root
export ROS_DISTRO=${ROS_DISTRO:-jazzy}
