"""QoS shared by the ros2 command and the launcher."""


def matching_policies(publishers):
    """(reliability, durability) for a subscription that must hear every publisher of a topic
    (their `TopicEndpointInfo`s), as ros2cli chooses them: reliable only if all publishers
    are, transient local (latched data) only if all are."""
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    reliable = bool(publishers) and all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in publishers)
    latched = bool(publishers) and all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                                       for p in publishers)
    return (ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
