"""The catalogue of the simulator's topics: one place for their names, types, QoS,
frames and lockstep behaviour (docs/ros_api.md, "Topics").

Used by the simulator node (publishers and subscriptions), resim, the example maker,
the test harness and the benchmarks. ROS-free: types are rosidl type names, QoS is a
class name resolved by the node (:data:`QOS`).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Topic:
    key: str            # short name used in code: "odom", "tf", "clock", ...
    name: str           # relative to the simulator's namespace, or absolute ("/tf")
    type: str           # rosidl type name, e.g. "nav_msgs/msg/Odometry"
    qos: str            # QoS class, a key of QOS
    frame: str | None   # header frame (a key of outputs.frames()), None: none or several
    partial: bool       # lockstep: also published at the control instants between publish instants
    state: bool         # a state stream: the mapping of sim.outputs fills it at publish instants
    subscribed: bool = False    # the simulator subscribes to it (an input)


@dataclass(frozen=True)
class QosClass:
    depth: int | None   # None: the node's qos_depth parameter
    reliable: bool = True
    transient_local: bool = False
    stream: bool = False    # one message per instant: the depth is at least qos_depth


#: QoS classes (every publisher offers reliable: it matches reliable and best-effort readers)
QOS = {
    "state": QosClass(None),                        # volatile, deep enough for bursts
    "tf": QosClass(100, stream=True),               # as tf2_ros
    "tf_static": QosClass(1, transient_local=True),
    "clock": QosClass(10, stream=True),
    "diagnostics": QosClass(10),
    # reliable: no lockstep period is lost; deep: a burst at the highest documented command
    # rate (MAX_COMMAND_RATE for 1 s) waits in the reader's history instead of replacing
    # older commands before the node takes them, so every command sent is counted
    "command": QosClass(1000),
}

#: commands per second a publisher may send (a burst of one second at this rate is never
#: dropped before it is counted: the command QoS depth, and the node drains its queue)
MAX_COMMAND_RATE = 1000

_T = Topic
#: key -> Topic, the state streams in the order resim reports them, then the others
TOPICS = {t.key: t for t in (
    _T("odom", "odom", "nav_msgs/msg/Odometry", "state", "odom", True, True),
    _T("pose", "pose", "geometry_msgs/msg/PoseStamped", "state", "odom", False, True),
    _T("tire_states", "tire_states", "vehicle_sim_msgs/msg/TireStates", "state", "odom", False, True),
    _T("suspension_state", "suspension_state", "vehicle_sim_msgs/msg/SuspensionState", "state", "base_link",
       False, True),
    _T("powertrain_state", "powertrain_state", "vehicle_sim_msgs/msg/PowertrainState", "state", "base_link",
       True, True),
    _T("steering_state", "steering_state", "vehicle_sim_msgs/msg/SteeringState", "state", "base_link", False,
       True),
    _T("imu", "imu", "sensor_msgs/msg/Imu", "state", "imu", False, True),
    _T("joint_states", "joint_states", "sensor_msgs/msg/JointState", "state", "base_link", False, True),
    _T("tf", "/tf", "tf2_msgs/msg/TFMessage", "tf", None, False, True),
    _T("clock", "/clock", "rosgraph_msgs/msg/Clock", "clock", None, True, True),
    _T("tf_static", "/tf_static", "tf2_msgs/msg/TFMessage", "tf_static", "base_link", False, False),
    _T("diagnostics", "diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "diagnostics", None, False, False),
    _T("command", "command", "vehicle_sim_msgs/msg/DriverCommand", "command", None, False, False, True),
    _T("initialpose", "initialpose", "geometry_msgs/msg/PoseWithCovarianceStamped", "command", "odom", False,
       False, True),
)}

#: the state streams (keys), in catalogue order
STATE_KEYS = tuple(k for k, t in TOPICS.items() if t.state)
#: what lockstep publishes at a control instant that is not a publish instant
PARTIAL_KEYS = tuple(k for k in STATE_KEYS if TOPICS[k].partial)
#: the topics the simulator node publishes / subscribes (keys)
PUBLISHED_KEYS = tuple(k for k, t in TOPICS.items() if not t.subscribed)
SUBSCRIBED_KEYS = tuple(k for k, t in TOPICS.items() if t.subscribed)
#: the topics a recorder takes by default (record: {topics: all})
RECORDED_KEYS = STATE_KEYS + ("tf_static", "diagnostics", "command")

#: The simulator node's state topics by name (relative names are in its namespace) and type.
STATE_TOPICS = {TOPICS[k].name: TOPICS[k].type for k in STATE_KEYS}


def namespace_prefix(namespace):
    """'/vehicle' for 'vehicle', '/vehicle/', '/vehicle'; '' for '', '/' or None."""
    ns = (namespace or "").strip("/")
    return "/" + ns if ns else ""


def topic_name(key, namespace):
    """The absolute name of catalogue topic ``key`` (or of a relative name) in ``namespace``."""
    rel = TOPICS[key].name if key in TOPICS else key
    if rel.startswith("/"):
        return rel
    return f"{namespace_prefix(namespace)}/{rel}"
