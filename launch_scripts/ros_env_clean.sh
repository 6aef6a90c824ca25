# Sourced by env.sh and setup.sh: takes a sourced system ROS installation (/opt/ros/...) out
# of the environment. Its PYTHONPATH, AMENT_PREFIX_PATH, CMAKE_PREFIX_PATH, LD_LIBRARY_PATH
# and PATH entries would shadow the venv's ROS 2 Jazzy wheels (another rclpy, other message
# libraries, another distribution's typesupport), which fails in confusing ways.
# shellcheck shell=bash
_mb_cleared=()
_mb_strip() {
  local var=$1 val part removed=0
  local -a parts kept=()
  val=${!var-}
  [ -n "$val" ] || return 0
  IFS=: read -r -a parts <<< "$val"
  for part in "${parts[@]}"; do
    case "$part" in
      /opt/ros/*) removed=1 ;;
      "") ;;
      *) kept+=("$part") ;;
    esac
  done
  [ "$removed" = 1 ] || return 0
  _mb_cleared+=("$var")
  if [ ${#kept[@]} -eq 0 ]; then
    unset "$var"
  else
    export "$var=$(IFS=:; echo "${kept[*]}")"
  fi
}
for _mb_v in PYTHONPATH AMENT_PREFIX_PATH CMAKE_PREFIX_PATH COLCON_PREFIX_PATH LD_LIBRARY_PATH \
             PKG_CONFIG_PATH PATH; do
  _mb_strip "$_mb_v"
done
if [ ${#_mb_cleared[@]} -gt 0 ]; then
  echo "[multibot] a system ROS environment (/opt/ros, ROS_DISTRO=${ROS_DISTRO:-?}) was sourced:" \
       "removed its entries from ${_mb_cleared[*]}; multibot uses its own ROS 2 Jazzy wheels" >&2
  unset ROS_DISTRO ROS_VERSION ROS_PYTHON_VERSION ROS_ETC_DIR ROS_PACKAGE_PATH
fi
unset _mb_v _mb_cleared
unset -f _mb_strip
