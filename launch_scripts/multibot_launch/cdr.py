"""The few fields the launcher's report needs, read straight from the CDR bytes of the
messages the run sends most: stamp and position (and yaw) of nav_msgs/Odometry and
geometry_msgs/PoseWithCovarianceStamped. rclpy's deserialization builds every field as a
Python object (both covariance matrices of an Odometry), about 0.1 ms a message here, and
the launcher takes some 600 of these a second of simulated time: on a loaded 2-core machine
that alone kept it seconds behind the run. Each function returns None for bytes that are not
such a message (too short, a bad encapsulation, a string running past the end); the caller
falls back to rclpy (see collect.py), so a message this cannot read is never lost.

Plain CDR (XCDR1) as ROS 2 sends it: a 4-byte encapsulation header (byte 1: 0 big-endian,
1 little-endian), then the fields, each aligned to its size counted from the end of that
header."""
import math
import struct

_HDR = 4


def _endian(data):
    if len(data) < _HDR + 12 or data[0] != 0 or data[1] not in (0, 1):
        return None
    return "<" if data[1] == 1 else ">"


def _string_end(data, e, pos):
    """The offset after the string at `pos` (aligned to 4 first), or None."""
    pos = _HDR + ((pos - _HDR + 3) & ~3)
    if pos + 4 > len(data):
        return None
    (n,) = struct.unpack_from(e + "I", data, pos)
    end = pos + 4 + n
    return end if n >= 1 and end <= len(data) else None


def _header(data):
    """(endian, stamp seconds, offset after the header) of a message starting with a
    std_msgs/Header, or None."""
    e = _endian(data)
    if e is None:
        return None
    sec, nsec = struct.unpack_from(e + "iI", data, _HDR)
    if nsec >= 1_000_000_000:
        return None
    end = _string_end(data, e, _HDR + 8)
    return None if end is None else (e, sec + nsec * 1e-9, end)


def _pose(data, e, pos, n):
    """`n` float64 from `pos` (aligned to 8 first), or None."""
    pos = _HDR + ((pos - _HDR + 7) & ~7)
    if pos + 8 * n > len(data):
        return None
    return struct.unpack_from(f"{e}{n}d", data, pos)


def _yaw(qx, qy, qz, qw):
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def odometry(data):
    """nav_msgs/Odometry -> (stamp, x, y, yaw), or None."""
    h = _header(data)
    if h is None:
        return None
    e, t, pos = h
    pos = _string_end(data, e, pos)   # child_frame_id
    if pos is None:
        return None
    p = _pose(data, e, pos, 7)
    if p is None:
        return None
    x, y, _, qx, qy, qz, qw = p
    return t, x, y, _yaw(qx, qy, qz, qw)


def pose_with_covariance_stamped(data):
    """geometry_msgs/PoseWithCovarianceStamped -> (stamp, x, y), or None."""
    h = _header(data)
    if h is None:
        return None
    e, t, pos = h
    p = _pose(data, e, pos, 3)
    return None if p is None else (t, p[0], p[1])


def clock(data):
    """rosgraph_msgs/Clock -> seconds, or None."""
    if len(data) < _HDR + 8 or data[0] != 0 or data[1] not in (0, 1):
        return None
    sec, nsec = struct.unpack_from("<iI" if data[1] == 1 else ">iI", data, _HDR)
    return sec + nsec * 1e-9 if nsec < 1_000_000_000 else None
