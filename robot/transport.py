"""ROS 2 topics for midca: Cyclone DDS speaking ROS 2's wire format, or rclpy where it exists.

ROS 2 Jazzy (``rclpy``) cannot be installed on every machine, but its default middleware talks
DDS, and the ``cyclonedds`` Python package speaks the same wire protocol as ROS 2's
``rmw_cyclonedds_cpp``.  A ROS 2 node sees the topics of this module when they follow ROS 2's
mapping, which this module does:

* topic names: ``rt`` + the ROS name (``/robot/joint_states`` is the DDS topic
  ``rt/robot/joint_states``), see :func:`dds_topic_name`;
* type names: ``<pkg>::msg::dds_::<Name>_`` (in cyclonedds Python the ``typename`` is written
  with dots, ``std_msgs.msg.dds_.String_``); fields in the ``.msg`` order; keyless;
* plain CDR (XCDR1) only: every reader and writer asks for XCDR1 and nothing else, since a
  writer offering only XCDR2 matches no ROS 2 reader;
* QoS as ROS 2's default profile: reliable, volatile, keep-last 10 (:func:`ros_default_qos`);
* the DDS domain is ``ROS_DOMAIN_ID`` (default 0), see :func:`domain_id`.

Loopback-only configuration
---------------------------
Importing this module sets the environment variable ``CYCLONEDDS_URI`` to the shipped file
``cyclonedds-loopback.xml`` (interface ``lo``, no multicast, the unicast peer 127.0.0.1),
unless ``CYCLONEDDS_URI`` is already set to something non-empty: a user's own setting always
wins.  :class:`Bus` repeats the same step just before it creates its DomainParticipant.
Cyclone DDS reads ``CYCLONEDDS_URI`` once, when the first DomainParticipant of a domain is
created in the process; so the setting must be in place BEFORE that, and a participant that
other code created earlier (for the same domain id) keeps the configuration it was made with.
Because the variable is process-wide, it also reaches ``rmw_cyclonedds_cpp`` under rclpy in
the same process when the user has not set ``CYCLONEDDS_URI``.

A ROS 2 Jazzy node on the same host reaches these participants with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``.

Choosing the backend
--------------------
:func:`make_bus` returns an :class:`RclpyBus` (a thin adapter over an rclpy node) when
``import rclpy`` works, and a Cyclone DDS :class:`Bus` otherwise.  Both offer the same
methods and take and give the message classes of this module.

Every wait here takes a timeout in seconds and returns by itself when it runs out.
"""
import dataclasses
import importlib
import importlib.resources
import os
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int32, sequence, uint32
from cyclonedds.internal import InvalidSample
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

__all__ = [
    "String_", "Time_", "Header_", "JointState_", "JointCommand_", "MESSAGE_TYPES",
    "CONFIG_FILE", "loopback_config_path", "use_loopback_config", "domain_id", "ros_default_qos",
    "dds_topic_name", "dds_type_name", "ros_type_name",
    "Bus", "Publisher", "Subscription",
    "RclpyBus", "RclpyPublisher", "RclpySubscription", "rclpy_available", "make_bus",
]


# --------------------------------------------------------------------------------------------
# Messages.  One class per ROS 2 message, named as ROS 2's DDS type (the trailing underscore
# included); fields in the order of the .msg file; no keys.  Every field has a default so that
# `JointState_()` is an empty message, like a ROS message constructed without arguments.
# --------------------------------------------------------------------------------------------

@dataclass
class String_(IdlStruct, typename="std_msgs.msg.dds_.String_"):
    """std_msgs/msg/String."""
    data: str = ""


@dataclass
class Time_(IdlStruct, typename="builtin_interfaces.msg.dds_.Time_"):
    """builtin_interfaces/msg/Time: seconds and nanoseconds since the epoch."""
    sec: int32 = 0
    nanosec: uint32 = 0

    @classmethod
    def from_seconds(cls, t: float) -> "Time_":
        ns = int(round(t * 1e9))
        return cls(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    @classmethod
    def now(cls) -> "Time_":
        ns = time.time_ns()
        return cls(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def to_seconds(self) -> float:
        return self.sec + self.nanosec * 1e-9


@dataclass
class Header_(IdlStruct, typename="std_msgs.msg.dds_.Header_"):
    """std_msgs/msg/Header."""
    stamp: Time_ = field(default_factory=Time_)
    frame_id: str = ""


@dataclass
class JointState_(IdlStruct, typename="sensor_msgs.msg.dds_.JointState_"):
    """sensor_msgs/msg/JointState."""
    header: Header_ = field(default_factory=Header_)
    name: sequence[str] = field(default_factory=list)
    position: sequence[float64] = field(default_factory=list)
    velocity: sequence[float64] = field(default_factory=list)
    effort: sequence[float64] = field(default_factory=list)


@dataclass
class JointCommand_(IdlStruct, typename="baxter_core_msgs.msg.dds_.JointCommand_"):
    """baxter_core_msgs/msg/JointCommand: Baxter's arm command.

    The mode constants are class attributes only (as in ROS 2, constants are not on the wire).
    """
    POSITION_MODE = 1
    VELOCITY_MODE = 2
    TORQUE_MODE = 3
    RAW_POSITION_MODE = 4

    mode: int32 = 0
    command: sequence[float64] = field(default_factory=list)
    names: sequence[str] = field(default_factory=list)


#: The ROS 2 name of each message class, e.g. "sensor_msgs/msg/JointState" -> JointState_.
MESSAGE_TYPES = {
    "std_msgs/msg/String": String_,
    "builtin_interfaces/msg/Time": Time_,
    "std_msgs/msg/Header": Header_,
    "sensor_msgs/msg/JointState": JointState_,
    "baxter_core_msgs/msg/JointCommand": JointCommand_,
}


def _typename(msg_type: type) -> str:
    if not (isinstance(msg_type, type) and issubclass(msg_type, IdlStruct)):
        raise TypeError(f"{msg_type!r} is not a message class (an IdlStruct)")
    name = msg_type.__idl_typename__
    parts = name.split(".")
    if len(parts) != 4 or parts[1] != "msg" or parts[2] != "dds_" or not parts[3].endswith("_"):
        raise TypeError(f"{msg_type.__name__}: type name {name!r} does not follow ROS 2's "
                        "'<pkg>.msg.dds_.<Name>_'")
    return name


def dds_type_name(msg_type: type) -> str:
    """The DDS type name of a message class: "sensor_msgs::msg::dds_::JointState_"."""
    return _typename(msg_type).replace(".", "::")


def ros_type_name(msg_type: type) -> str:
    """The ROS 2 name of a message class: "sensor_msgs/msg/JointState"."""
    pkg, _msg, _dds, name = _typename(msg_type).split(".")
    return f"{pkg}/msg/{name[:-1]}"


# --------------------------------------------------------------------------------------------
# Configuration: loopback file, domain, QoS, names.
# --------------------------------------------------------------------------------------------

CONFIG_FILE = "cyclonedds-loopback.xml"


def loopback_config_path() -> Path:
    """The shipped loopback configuration file (package data of midca.robot)."""
    resource = importlib.resources.files("midca.robot") / CONFIG_FILE
    path = Path(str(resource))
    if not path.is_file():
        raise FileNotFoundError(f"{CONFIG_FILE} is not a file on disk (looked at {path})")
    return path


def use_loopback_config() -> str:
    """Point CYCLONEDDS_URI at the loopback file unless it is set already; return its value.

    Must run before the process creates its first DomainParticipant (see the module notes);
    importing this module runs it once, and every :class:`Bus` runs it again.
    """
    current = os.environ.get("CYCLONEDDS_URI", "")
    if current.strip():
        return current
    # Not Path.as_uri(): Cyclone DDS takes the path after "file://" as it is, unescaped.
    uri = "file://" + str(loopback_config_path())
    os.environ["CYCLONEDDS_URI"] = uri
    return uri


def domain_id() -> int:
    """The DDS domain: ROS_DOMAIN_ID, 0 when unset or empty (as ROS 2 does)."""
    text = os.environ.get("ROS_DOMAIN_ID", "").strip() or "0"
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"ROS_DOMAIN_ID must be an integer, not {text!r}") from None
    if not 0 <= value <= 232:                       # 232: the last one with the default ports
        raise ValueError(f"ROS_DOMAIN_ID must be between 0 and 232, not {value}")
    return value


def ros_default_qos() -> Qos:
    """ROS 2's default QoS profile: reliable, volatile, keep-last 10; XCDR1 data only."""
    return Qos(
        Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
        Policy.Durability.Volatile,
        Policy.History.KeepLast(10),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    )


def dds_topic_name(ros_topic: str) -> str:
    """ROS 2's DDS name for a topic: "/robot/joint_states" -> "rt/robot/joint_states".

    A relative name ("chatter") resolves against the root namespace, as for a node in "/".
    """
    if not isinstance(ros_topic, str):
        raise TypeError(f"a topic name is a string, not {ros_topic!r}")
    name = ros_topic if ros_topic.startswith("/") else "/" + ros_topic
    if (name == "/" or name.endswith("/") or "//" in name or name.startswith("/~")
            or any(not (c.isascii() and (c.isalnum() or c in "_/")) for c in name)):
        raise ValueError(f"not a valid ROS 2 topic name: {ros_topic!r}")
    return "rt" + name


# Set CYCLONEDDS_URI at import, before any participant of ours can exist.
use_loopback_config()


# --------------------------------------------------------------------------------------------
# The Cyclone DDS bus.
# --------------------------------------------------------------------------------------------

_BATCH = 64            # samples taken from DDS at a time
_MAX_ROUNDS = 10_000   # hard cap on the rounds of any loop below (each also has a deadline)
_POLL = 0.01           # seconds between polls of a match count


def _destroy(entity) -> None:
    """Delete a cyclonedds entity now (its __del__ deletes it once and forgets it)."""
    if entity is not None:
        entity.__del__()


def _endpoints(handles, data) -> list:
    """The endpoint records of matched handles (one may leave between the two calls: None)."""
    return [e for e in map(data, handles) if e is not None]


def _poll_until(predicate, timeout: float) -> bool:
    deadline = time.monotonic() + max(0.0, timeout)
    for _ in range(_MAX_ROUNDS):
        if predicate():
            return True
        left = deadline - time.monotonic()
        if left <= 0:
            return False
        time.sleep(min(_POLL, left))
    return predicate()


class Publisher:
    """A DDS writer on a ROS 2 topic.  Made by :meth:`Bus.publisher`."""

    def __init__(self, bus: "Bus", topic: str, msg_type: type, dds_topic: Topic):
        self.bus = bus
        self.topic = topic
        self.dds_topic = dds_topic.get_name()
        self.msg_type = msg_type
        self._writer = DataWriter(bus.participant, dds_topic, qos=ros_default_qos())

    def publish(self, msg) -> None:
        if self._writer is None:
            raise RuntimeError(f"publisher on {self.topic} is closed")
        if not isinstance(msg, self.msg_type):
            raise TypeError(f"{self.topic} carries {self.msg_type.__name__}, not {type(msg).__name__}")
        self._writer.write(msg)

    def subscriber_count(self) -> int:
        """How many readers (local or remote) match this writer now."""
        return self._writer.get_publication_matched_status().current_count

    def wait_for_subscribers(self, count: int = 1, timeout: float = 5.0) -> bool:
        """Wait at most timeout seconds until at least count readers match; True if they do."""
        return _poll_until(lambda: self.subscriber_count() >= count, timeout)

    def wait_for_acks(self, timeout: float = 5.0) -> bool:
        """Wait at most timeout seconds until every matched reader acknowledged all samples."""
        return bool(self._writer.wait_for_acks(duration(seconds=max(0.0, timeout))))

    def matched_readers(self) -> list:
        """The DcpsEndpoint records (topic_name, type_name, qos, ...) of the matched readers."""
        return _endpoints(self._writer.get_matched_subscriptions(),
                          self._writer.get_matched_subscription_data)

    def close(self) -> None:
        writer, self._writer = self._writer, None
        _destroy(writer)


class Subscription:
    """A DDS reader on a ROS 2 topic.  Made by :meth:`Bus.subscription`.

    :meth:`take` returns only valid samples: the invalid samples DDS delivers when an instance
    changes state (a writer leaving, say) are dropped and counted in :attr:`skipped`.  Each
    sample keeps the DDS ``sample_info`` attribute cyclonedds gives it (source_timestamp, ...).
    """

    def __init__(self, bus: "Bus", topic: str, msg_type: type, dds_topic: Topic):
        self.bus = bus
        self.topic = topic
        self.dds_topic = dds_topic.get_name()
        self.msg_type = msg_type
        self.skipped = 0
        self._ready = deque()
        self._reader = DataReader(bus.participant, dds_topic, qos=ros_default_qos())
        self._condition = ReadCondition(
            self._reader, SampleState.Any | ViewState.Any | InstanceState.Any)
        self._waitset = WaitSet(bus.participant)
        self._waitset.attach(self._condition)

    def _drain(self) -> None:
        """Move what DDS holds into the ready queue, dropping invalid samples."""
        if self._reader is None:
            raise RuntimeError(f"subscription on {self.topic} is closed")
        for _ in range(_MAX_ROUNDS):
            batch = self._reader.take(N=_BATCH)
            for sample in batch:
                info = getattr(sample, "sample_info", None)
                if isinstance(sample, InvalidSample) or info is None or not info.valid_data:
                    self.skipped += 1
                else:
                    self._ready.append(sample)
            if len(batch) < _BATCH:
                return

    def take(self, max_samples: int | None = None) -> list:
        """The valid samples received so far (at most max_samples), oldest first; never blocks."""
        self._drain()
        count = len(self._ready) if max_samples is None else min(max_samples, len(self._ready))
        return [self._ready.popleft() for _ in range(count)]

    def wait(self, timeout: float) -> bool:
        """Block at most timeout seconds until a valid sample is ready; True if one is."""
        deadline = time.monotonic() + max(0.0, timeout)
        for _ in range(_MAX_ROUNDS):
            self._drain()
            if self._ready:
                return True
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            self._waitset.wait(duration(seconds=left))
        self._drain()
        return bool(self._ready)

    def publisher_count(self) -> int:
        """How many writers (local or remote) match this reader now."""
        return self._reader.get_subscription_matched_status().current_count

    def wait_for_publishers(self, count: int = 1, timeout: float = 5.0) -> bool:
        """Wait at most timeout seconds until at least count writers match; True if they do."""
        return _poll_until(lambda: self.publisher_count() >= count, timeout)

    def matched_writers(self) -> list:
        """The DcpsEndpoint records (topic_name, type_name, qos, ...) of the matched writers."""
        return _endpoints(self._reader.get_matched_publications(),
                          self._reader.get_matched_publication_data)

    def close(self) -> None:
        waitset, condition, reader = self._waitset, self._condition, self._reader
        self._waitset = self._condition = self._reader = None
        if waitset is not None and condition is not None:
            waitset.detach(condition)
        for entity in (waitset, condition, reader):
            _destroy(entity)
        self._ready.clear()


class Bus:
    """One DDS DomainParticipant on ROS 2's terms; makes publishers and subscriptions.

    ``Bus()`` joins the domain ROS_DOMAIN_ID (or ``domain`` when given) with the loopback
    configuration unless CYCLONEDDS_URI says otherwise.  Use it as a context manager, or call
    :meth:`close`, which deletes the participant and everything made from it.
    """

    def __init__(self, domain: int | None = None):
        use_loopback_config()                      # before the DomainParticipant, always
        self.domain = domain_id() if domain is None else int(domain)
        self.participant = DomainParticipant(self.domain)
        self._topics: dict[str, Topic] = {}
        self._endpoints: list = []

    def _topic(self, topic: str, msg_type: type) -> Topic:
        if self.participant is None:
            raise RuntimeError("the bus is closed")
        _typename(msg_type)
        name = dds_topic_name(topic)
        existing = self._topics.get(name)
        if existing is None:
            existing = Topic(self.participant, name, msg_type, qos=ros_default_qos())
            self._topics[name] = existing
        elif existing.data_type is not msg_type:
            raise TypeError(f"{topic} already carries {existing.data_type.__name__} on this bus, "
                            f"not {msg_type.__name__}")
        return existing

    def publisher(self, topic: str, msg_type: type) -> Publisher:
        """A writer of msg_type on the ROS 2 topic ``topic`` (e.g. "/robot/joint_states")."""
        pub = Publisher(self, topic, msg_type, self._topic(topic, msg_type))
        self._endpoints.append(pub)
        return pub

    def subscription(self, topic: str, msg_type: type) -> Subscription:
        """A reader of msg_type on the ROS 2 topic ``topic``."""
        sub = Subscription(self, topic, msg_type, self._topic(topic, msg_type))
        self._endpoints.append(sub)
        return sub

    def close(self) -> None:
        """Delete every reader, writer and topic of this bus, then its participant.  Idempotent."""
        if self.participant is None:
            return
        for endpoint in reversed(self._endpoints):
            endpoint.close()
        self._endpoints.clear()
        for topic in self._topics.values():
            _destroy(topic)
        self._topics.clear()
        participant, self.participant = self.participant, None
        _destroy(participant)

    def __enter__(self) -> "Bus":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# --------------------------------------------------------------------------------------------
# The rclpy seam.  A thin adapter with the methods of Bus; it converts between the message
# classes above and the ROS 2 message classes field by field.  midca does not install rclpy
# yet, so nothing here calls it unless the user has.
# --------------------------------------------------------------------------------------------

def rclpy_available() -> bool:
    """True when ``import rclpy`` works."""
    try:
        import rclpy  # noqa: F401
    except ImportError:
        return False
    return True


def _ros_message_class(msg_type: type):
    """The generated ROS 2 class of a message class, e.g. sensor_msgs.msg.JointState."""
    pkg, _msg, _dds, name = _typename(msg_type).split(".")
    return getattr(importlib.import_module(f"{pkg}.msg"), name[:-1])


def _nested_fields(msg_type: type) -> dict:
    """The fields of msg_type whose values are messages themselves: name -> class."""
    blank = msg_type()
    return {f.name: type(getattr(blank, f.name)) for f in dataclasses.fields(msg_type)
            if isinstance(getattr(blank, f.name), IdlStruct)}


def _to_ros(sample, ros_class):
    nested = _nested_fields(type(sample))
    msg = ros_class()
    for f in dataclasses.fields(sample):
        value = getattr(sample, f.name)
        if f.name in nested:
            value = _to_ros(value, type(getattr(msg, f.name)))
        elif isinstance(value, list):
            value = list(value)
        setattr(msg, f.name, value)
    return msg


def _from_ros(msg, msg_type: type):
    nested = _nested_fields(msg_type)
    values = {}
    for f in dataclasses.fields(msg_type):
        value = getattr(msg, f.name)
        if f.name in nested:
            value = _from_ros(value, nested[f.name])
        elif not isinstance(value, (str, bytes, int, float)):
            value = list(value)                    # array.array, numpy arrays, sequences
        values[f.name] = value
    return msg_type(**values)


class RclpyPublisher:
    """An rclpy publisher that takes the message classes of this module."""

    def __init__(self, bus: "RclpyBus", topic: str, msg_type: type):
        self.bus, self.topic, self.msg_type = bus, topic, msg_type
        self.dds_topic = dds_topic_name(topic)
        self._ros_class = _ros_message_class(msg_type)
        self._pub = bus.node.create_publisher(self._ros_class, topic, 10)

    def publish(self, msg) -> None:
        if not isinstance(msg, self.msg_type):
            raise TypeError(f"{self.topic} carries {self.msg_type.__name__}, not {type(msg).__name__}")
        self._pub.publish(_to_ros(msg, self._ros_class))

    def subscriber_count(self) -> int:
        return self._pub.get_subscription_count()

    def wait_for_subscribers(self, count: int = 1, timeout: float = 5.0) -> bool:
        return _poll_until(lambda: self.subscriber_count() >= count, timeout)

    def wait_for_acks(self, timeout: float = 5.0) -> bool:
        from rclpy.duration import Duration
        return bool(self._pub.wait_for_all_acked(Duration(nanoseconds=int(max(0.0, timeout) * 1e9))))

    def close(self) -> None:
        if self._pub is not None:
            self.bus.node.destroy_publisher(self._pub)
            self._pub = None


class RclpySubscription:
    """An rclpy subscription with the take/wait of :class:`Subscription`."""

    def __init__(self, bus: "RclpyBus", topic: str, msg_type: type):
        self.bus, self.topic, self.msg_type = bus, topic, msg_type
        self.dds_topic = dds_topic_name(topic)
        self.skipped = 0                           # rclpy never hands out invalid samples
        self._ready = deque()
        self._sub = bus.node.create_subscription(
            _ros_message_class(msg_type), topic, lambda m: self._ready.append(m), 10)

    def take(self, max_samples: int | None = None) -> list:
        for _ in range(_BATCH):                    # run the callbacks already due
            before = len(self._ready)
            self.bus.spin_once(0.0)
            if len(self._ready) == before:
                break
        count = len(self._ready) if max_samples is None else min(max_samples, len(self._ready))
        return [_from_ros(self._ready.popleft(), self.msg_type) for _ in range(count)]

    def wait(self, timeout: float) -> bool:
        deadline = time.monotonic() + max(0.0, timeout)
        for _ in range(_MAX_ROUNDS):
            if self._ready:
                return True
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            self.bus.spin_once(left)
        return bool(self._ready)

    def publisher_count(self) -> int:
        return self.bus.node.count_publishers(self.topic)

    def wait_for_publishers(self, count: int = 1, timeout: float = 5.0) -> bool:
        return _poll_until(lambda: self.publisher_count() >= count, timeout)

    def close(self) -> None:
        if self._sub is not None:
            self.bus.node.destroy_subscription(self._sub)
            self._sub = None


class RclpyBus:
    """The rclpy counterpart of :class:`Bus`: one rclpy node, same methods."""

    def __init__(self, node_name: str = "midca"):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self._rclpy = rclpy
        self._owns_context = not rclpy.ok()
        if self._owns_context:
            rclpy.init()
        self.node = rclpy.create_node(node_name)
        self._executor = SingleThreadedExecutor()
        self._executor.add_node(self.node)
        self._endpoints: list = []

    def spin_once(self, timeout: float) -> None:
        """Run at most one due callback, waiting at most timeout seconds for one."""
        self._executor.spin_once(timeout_sec=max(0.0, timeout))

    def publisher(self, topic: str, msg_type: type) -> RclpyPublisher:
        pub = RclpyPublisher(self, topic, msg_type)
        self._endpoints.append(pub)
        return pub

    def subscription(self, topic: str, msg_type: type) -> RclpySubscription:
        sub = RclpySubscription(self, topic, msg_type)
        self._endpoints.append(sub)
        return sub

    def close(self) -> None:
        if self.node is None:
            return
        for endpoint in reversed(self._endpoints):
            endpoint.close()
        self._endpoints.clear()
        self._executor.remove_node(self.node)
        self.node.destroy_node()
        self.node = None
        if self._owns_context:
            self._rclpy.try_shutdown()

    def __enter__(self) -> "RclpyBus":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def make_bus(node_name: str = "midca", domain: int | None = None):
    """An :class:`RclpyBus` when ``import rclpy`` works, else a Cyclone DDS :class:`Bus`.

    ``domain`` applies to the Cyclone DDS bus only (rclpy takes ROS_DOMAIN_ID itself);
    ``node_name`` to the rclpy one only.
    """
    if rclpy_available():
        return RclpyBus(node_name)
    return Bus(domain)
