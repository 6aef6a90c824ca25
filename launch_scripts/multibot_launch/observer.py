"""The launcher's own rclpy node in the run's domain: the graph (which nodes are up, which
topics they publish), raw subscriptions (one per topic, serving both the recorder and the
collector), service calls. Raw subscriptions hand over the CDR bytes unchanged; consumers
that need the message deserialize it themselves."""
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions

from multibot_ros2 import interfaces
from multibot_ros2 import spin as spinning
from multibot_ros2.qos import matching_policies

RELIABLE = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
# /clock (100 Hz of simulated time, best effort): a second of it at rtf 1 survives a slow pass
# of the executor over the other topics (depth 10 kept 1 message in 20 on a loaded machine).
CLOCK = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def msg_class(type_name):
    """`pkg/msg/Name` -> the rclpy class, or None when the package is not importable."""
    try:
        return interfaces.interface_class(type_name)
    except (ValueError, LookupError, ImportError, AttributeError):
        return None


class Topic:
    """One subscription and its consumers: raw handlers (bytes) and decoded handlers (msg)."""

    def __init__(self, name, type_name, cls, qos):
        self.name, self.type_name, self.cls, self.qos = name, type_name, cls, qos
        self.raw = []
        self.decoded = []
        self.sub = None
        self.count = 0
        self.decode_every = 1     # decode one message in N for the decoded handlers
        # Latched topics keep their last message for consumers that join later (the recorder).
        self.latched = qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
        self.last = None


    # At most this many queued messages are taken per executor callback (see __call__): enough
    # to spare the executor most of its wait-set rebuilds, few enough that one busy topic does
    # not hold the others up (a drain of 256 went on taking what arrived meanwhile and gave
    # the other topics two thirds of their share: tests/test_observer.py).
    DRAIN = 32

    def __call__(self, data):
        """The executor's callback: this message, then whatever else is queued on the
        subscription (taken directly: rclpy's executor rebuilds its wait set of every
        entity for each single message, about 1 ms here with 70 subscriptions, so a 50 Hz
        reliable topic per robot outran it and its queue ran seconds late)."""
        self._handle(data)
        for _ in range(self.DRAIN):
            try:
                with self.sub.handle:
                    taken = self.sub.handle.take_message(self.sub.msg_type, self.sub.raw)
            except Exception:  # noqa: BLE001 (destroyed meanwhile: the executor's turn)
                return
            if taken is None:
                return
            self._handle(taken[0])

    def _handle(self, data):
        self.count += 1
        if self.latched:
            self.last = data
        for h in self.raw:
            h(self, data)
        if self.decoded and self.count % self.decode_every == 0:
            msg = deserialize_message(data, self.cls)
            for h in self.decoded:
                h(msg)


class Observer:
    def __init__(self, domain, name="multibot_launch"):
        self.domain = domain
        self.name = name
        self.topics = {}
        self._join()

    def _join(self):
        self.context = rclpy.Context()
        # The launcher handles SIGINT/SIGTERM itself (a clean stop of every node first).
        rclpy.init(context=self.context, domain_id=self.domain, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(self.name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.clients = {}
        for t in self.topics.values():
            self._create(t)

    def _create(self, t):
        t.sub = self.node.create_subscription(t.cls, t.name, t, t.qos, raw=True)

    def rejoin(self):
        """A fresh participant (see docs/known-issues.md: an rclpy participant that was
        already running now and then never lists a Rust node that a later one sees)."""
        self.close()
        self._join()

    def close(self):
        try:
            self.executor.shutdown()
            self.node.destroy_node()
            rclpy.shutdown(context=self.context)
        except Exception:  # noqa: BLE001 (best effort at shutdown)
            pass

    def topic(self, name, type_name, qos):
        """The subscription of `name` (created on first use; the first QoS stays)."""
        t = self.topics.get(name)
        if t is None:
            cls = msg_class(type_name)
            if cls is None:
                return None
            t = Topic(name, type_name, cls, qos)
            self._create(t)
            self.topics[name] = t
        return t

    def on_raw(self, name, type_name, qos, handler):
        """Calls `handler(topic, data)` with the CDR bytes of each message of `name`."""
        t = self.topic(name, type_name, qos)
        if t is not None:
            t.raw.append(handler)
        return t

    def on_message(self, name, type_name, qos, handler):
        """Calls `handler(msg)` with each decoded message of `name`."""
        t = self.topic(name, type_name, qos)
        if t is not None:
            t.decoded.append(handler)
        return t

    def spin(self, seconds):
        spinning.spin_for(self.executor, seconds)

    # --- graph ------------------------------------------------------------------------
    def nodes(self):
        return {f"{ns.rstrip('/')}/{n}" for n, ns in self.node.get_node_names_and_namespaces()}

    def publishes(self, fqn, topics):
        """Whether the node `fqn` publishes every topic of `topics` (as the graph says)."""
        if not topics:
            return True
        ns, _, name = fqn.rpartition("/")
        try:
            have = {t for t, _ in self.node.get_publisher_names_and_types_by_node(name, ns or "/")}
        except Exception:  # noqa: BLE001 (node left the graph meanwhile)
            return False
        return set(topics) <= have

    def unmatched(self, required=()):
        """The subscribed topics whose publishers (as the graph lists them, and at least one
        for each topic of `required`: a participant that just joined may not list them
        yet) are not all matched to this node's subscription yet: data they send now would
        be lost to it."""
        out = []
        for name, t in self.topics.items():
            try:
                listed = self.node.count_publishers(name)
                matched = t.sub.get_publisher_count()
            except Exception:  # noqa: BLE001 (the graph changes under us)
                continue
            if matched < max(listed, 1 if name in required else 0):
                out.append(name)
        return sorted(out)

    def topic_types(self):
        return {name: types[0] for name, types in self.node.get_topic_names_and_types() if types}

    def qos_for(self, topic):
        """A QoS that matches every publisher of `topic`: best-effort if any publisher is,
        transient-local (latched data) if all are."""
        pubs = self.node.get_publishers_info_by_topic(topic)
        if not pubs:
            return None
        reliability, durability = matching_policies(pubs)
        small = reliability == ReliabilityPolicy.BEST_EFFORT or durability == DurabilityPolicy.TRANSIENT_LOCAL
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10 if small else 200,
                          reliability=reliability, durability=durability)

    def client(self, srv_type, name):
        """The client of service `name` (kept: create it early, so that by the first call the
        server has long matched its response reader)."""
        if name not in self.clients:
            self.clients[name] = self.node.create_client(srv_type, name)
        return self.clients[name]

    def call(self, srv_type, name, request, timeout=10.0):
        """One service call (no retries: a repeated request would run a non-idempotent
        service twice); None when the service never appears or does not answer in time."""
        client = self.client(srv_type, name)
        end = time.monotonic() + timeout
        while not client.service_is_ready() and time.monotonic() < end:
            spinning.spin_once(self.executor)
        if not client.service_is_ready():
            return None
        fut = client.call_async(request)
        while not fut.done() and time.monotonic() < end:
            spinning.spin_once(self.executor)
        if fut.done():
            return fut.result()
        client.remove_pending_request(fut)
        return None
