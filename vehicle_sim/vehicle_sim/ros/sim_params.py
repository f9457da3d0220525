"""The simulator node's parameters: declaration, validation (a clear error naming the
parameter and the value) and their translation into the session's configuration.

Precedence: built-in defaults < the ``scenario`` file < ``--ros-args -p`` /
``--params-file``. Dynamic: ``initial.*`` (read by ~/reset), ``command_timeout``, ``command_max_age``,
``lockstep_timeout``, ``exit_ack_timeout``, ``wait_for_command``,
``safe_command.*``, ``duration``, ``real_time_factor``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from ..config import scenario as scenario_mod
from . import command_interfaces, foxglove_bridge

NS_PER_S = 1_000_000_000

#: automatic writer history depth (qos_depth 0): realtime keeps the few newest messages
#: for a slow reader (stale states are worth nothing to it); lockstep and fast keep
#: 10000 (100 s at 100 Hz): their readers want every message, and a writer's history
#: costs memory only for what a reader has not yet acknowledged
REALTIME_DEPTH = 50
PACED_DEPTH = 10000

# name: (default, description). Defaults of None come from the scenario file (or the
# fallback in brackets).
PARAMETERS = {
    "scenario": ("", "scenario YAML file (see vehicle_sim.config.scenario); '' = none"),
    "vehicle": (None, "vehicle YAML path or shipped vehicle name [paper_double_wishbone]"),
    "initial.x": (None, "m, initial CG x in odom (read at start and by ~/reset) [0]"),
    "initial.y": (None, "m [0]"),
    "initial.yaw": (None, "rad [0]"),
    "initial.speed": (None, "m/s along the heading [0]"),
    "initial.gear": (None, "-1, 0, 1..n [0]"),
    "physics_rate": (None, "Hz [1000]"),
    "publish_rate": (None, "Hz, state topics and /tf [100]"),
    "control_rate": (None, "Hz, lockstep control period [publish_rate]"),
    "diagnostics_rate": (None, "Hz of wall-clock time [2]"),
    "integrator": (None, "rk4 | euler | semi_implicit_euler [rk4]"),
    "mode": (None, "realtime | fast | lockstep [realtime]"),
    "real_time_factor": (None, "realtime mode: target sim seconds per wall second [1.0]"),
    "namespace": (None, "topic namespace [the node's namespace, or /vehicle]"),
    "frame_prefix": ("", "prefix of every frame id (e.g. 'car1/')"),
    "command_timeout": (None, "s of simulation time without a valid command before the safe command [0.5]"),
    "command_max_age": (None, "s of simulation time a command's stamp may lag; older, or ahead of simulation "
                              "time, is rejected; realtime/fast: stamp 0 = now [0.5]"),
    "safe_command.throttle": (None, "[0]"),
    "safe_command.brake": (None, "[0.5]"),
    "safe_command.clutch": (None, "[1.0]"),
    "safe_command.gear": (None, "gear of the safe command; -99 keeps the last valid gear [-99]"),
    "safe_command.steering_wheel_angle": (None, "rad; nan keeps the last valid angle [nan]"),
    "duration": (None, "s of simulation time, then the node exits 0; 0 = run until stopped [0]"),
    "start_paused": (False, "start paused (call ~/resume)"),
    "resume_when_matched": ("", "'/TOPIC:COUNT,...': ~/resume waits until this node's endpoint on each TOPIC is "
                                "matched with COUNT peers (vsim launch sets it; see ros/sim_resume.py)"),
    "wait_for_command": (False, "realtime/fast: hold the car at t = 0 until the first valid command"),
    "lockstep_resend": (0.25, "lockstep: wall s without the period's command before the state is re-sent"),
    "lockstep_timeout": (0.0, "lockstep: wall s to wait for a command before advancing anyway; 0 = forever"),
    "exit_ack_timeout": (0.0, "wall s the node waits at exit for its reliable readers to acknowledge the last "
                              "messages; 0 = automatic: 10 in lockstep and fast, 1 in realtime (vsim launch "
                              "lowers it once a driver died: a dead reader never acknowledges)"),
    "max_catch_up": (0.5, "realtime: s of lag after which the clock is re-based (time dropped)"),
    "qos_depth": (0, "history depth of the state topics (/tf and /clock: at least that); 0 = automatic: "
                     f"{REALTIME_DEPTH} in realtime, {PACED_DEPTH} in lockstep and fast (a reader that falls "
                     "behind a simulator paced by nothing else, a recorder on a loaded machine, finds what it "
                     "has not taken still there)"),
    "executor": ("events", "events (rclpy.experimental.EventsExecutor) | single"),
    "on_model_error": ("pause", "pause | exit (exit code 3)"),
    "realtime_priority": (0, "realtime: SCHED_FIFO priority of the physics loop; 0 = normal scheduling"),
    "publish_tf": (True, "publish /tf and /tf_static"),
    "robot_description_topic": ("/robot_description", "latched URDF of the car (std_msgs/String); '' = none"),
    "publish_clock": (True, "publish /clock (in a fleet only the first vehicle does)"),
    "publish_thread": (True, "realtime: the state messages are sent by a thread that does not hold the GIL "
                             "(ros/sim_sender.py); false: from the loop, in the slack before the next physics tick"),
}
PARAMETERS.update(command_interfaces.PARAMETERS)     # command_interface, low_level.*, actuators.*, twist.*
PARAMETERS.update(foxglove_bridge.PARAMETERS)        # foxglove, foxglove_host, foxglove_port
#: sensor noise (vehicle_sim.sim.noise; off while every figure is 0)
NOISE_PARAMETERS = {
    "noise.seed": (0, "seed of the sensor noise (same seed: same noise)"),
    "noise.imu.gyro_std": ([0.0] * 3, "rad/s per axis, white"),
    "noise.imu.gyro_bias_walk": ([0.0] * 3, "rad/s per sqrt(s) per axis, bias random walk"),
    "noise.imu.accel_std": ([0.0] * 3, "m/s^2 per axis, white"),
    "noise.imu.accel_bias_walk": ([0.0] * 3, "m/s^2 per sqrt(s) per axis, bias random walk"),
    "noise.odom.pose_std": ([0.0] * 6, "m x3, rad x3 (roll, pitch, yaw)"),
    "noise.odom.twist_std": ([0.0] * 6, "m/s x3, rad/s x3"),
    "noise.wheel_speed_resolution": (0.0, "rad/s, joint_states wheel spin rates quantised; 0 = exact"),
}
PARAMETERS.update(NOISE_PARAMETERS)
STATIC = {"vehicle", "physics_rate", "publish_rate", "control_rate", "integrator", "mode", "namespace",
          "frame_prefix", "qos_depth", "executor", "scenario", "robot_description_topic", "publish_clock",
          "resume_when_matched", "publish_thread"}
STATIC |= set(command_interfaces.PARAMETERS) | set(foxglove_bridge.PARAMETERS) | set(NOISE_PARAMETERS)
KEEP_GEAR = -99


class ConfigurationError(ValueError):
    pass


@dataclass
class NodeConfig:
    """The validated parameters (``p``: every parameter's raw value, by name)."""

    p: dict
    scenario: object
    terrain: object
    mode: str
    integrator: str
    physics_rate: float
    publish_rate: float
    control_rate: float
    diagnostics_rate: float
    real_time_factor: float
    ns: str
    frame_prefix: str
    lockstep_resend: float
    lockstep_timeout: float
    max_catch_up: float
    qos_depth: int
    interface: dict | None = None      # command_interfaces.configure(); None: pedals (DriverCommand)
    noise: object = None               # sim.noise.NoiseConfig when any noise is on


def declared_names():
    """Every parameter the simulator node declares (``configure`` declares exactly these),
    and rclpy's own ``use_sim_time``."""
    return (set(PARAMETERS) | set(NOISE_PARAMETERS) | set(command_interfaces.PARAMETERS)
            | set(foxglove_bridge.PARAMETERS) | {"use_sim_time"})


def help_text(doc):
    lines = [doc, "Parameters:"]
    for k, (d, desc) in PARAMETERS.items():
        lines.append(f"  {k:36s} {desc}" + (f" (default {d!r})" if d is not None else ""))
    return "\n".join(lines)


def _scenario_defaults(sc, has_scenario, ns_default):
    safe = sc.safe_command
    return {
        "vehicle": sc.vehicle,
        "initial.x": sc.initial.x, "initial.y": sc.initial.y, "initial.yaw": sc.initial.yaw,
        "initial.speed": sc.initial.speed, "initial.gear": sc.initial.gear,
        "physics_rate": sc.physics_rate, "publish_rate": sc.publish_rate,
        "control_rate": sc.control_rate if has_scenario else 0.0,
        "diagnostics_rate": sc.diagnostics_rate, "integrator": sc.integrator, "mode": sc.mode,
        "real_time_factor": sc.real_time_factor, "namespace": ns_default,
        "command_timeout": sc.command_timeout, "command_max_age": sc.command_max_age,
        "safe_command.throttle": safe["throttle"], "safe_command.brake": safe["brake"],
        "safe_command.clutch": safe["clutch"],
        "safe_command.gear": KEEP_GEAR if safe["gear"] is None else safe["gear"],
        "safe_command.steering_wheel_angle": (math.nan if safe["steering_wheel_angle"] is None
                                              else safe["steering_wheel_angle"]),
        "duration": sc.duration or 0.0,
    }


def configure(declare, node_namespace, scenario=None):
    """Declare every parameter (``declare(name, default) -> value``) and validate them;
    returns a :class:`NodeConfig` or raises ConfigurationError. ``scenario``: a loaded
    Scenario to use instead of the ``scenario`` parameter's file (a fleet's member)."""
    sc_path = declare("scenario", "")
    if scenario is not None:
        sc_path = ""
    if sc_path:
        try:
            scenario = scenario_mod.load(sc_path)
        except scenario_mod.ScenarioError as e:
            raise ConfigurationError(str(e)) from None
    sc = scenario or scenario_mod.Scenario(path="<defaults>", name="default",
                                           vehicle=os.path.join(scenario_mod.VEHICLE_DIR,
                                                                "paper_double_wishbone.yaml"))
    ns_default = node_namespace
    if ns_default == "/":
        ns_default = sc.namespace if scenario else "/vehicle"
    defaults = _scenario_defaults(sc, scenario is not None, ns_default)
    p = {name: declare(name, defaults.get(name, default)) for name, (default, _) in PARAMETERS.items()
         if name != "scenario"}

    def num(name, lo=None, lo_open=False, integer=False):
        v = p[name]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or (not integer and not math.isfinite(v)):
            raise ConfigurationError(f"parameter '{name}' = {v!r}: expected a number")
        if integer and int(v) != v:
            raise ConfigurationError(f"parameter '{name}' = {v!r}: expected an integer")
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise ConfigurationError(f"parameter '{name}' = {v!r}: must be {'>' if lo_open else '>='} {lo}")
        return int(v) if integer else float(v)

    def choice(name, options):
        if p[name] not in options:
            raise ConfigurationError(f"parameter '{name}' = {p[name]!r}: expected one of {', '.join(options)}")
        return p[name]

    mode = choice("mode", scenario_mod.MODES)
    integrator = choice("integrator", scenario_mod.INTEGRATORS)
    physics_rate = num("physics_rate", 0.0, True)
    publish_rate = num("publish_rate", 0.0, True)
    cr = num("control_rate", 0.0)
    control_rate = cr if cr > 0 else publish_rate
    diagnostics_rate = num("diagnostics_rate", 0.0, True)
    real_time_factor = num("real_time_factor", 0.0, True)

    def rate_error(where, value, why):
        raise ConfigurationError(f"parameter '{where.split('.')[-1]}_rate' = {value!r}: {why}")

    scenario_mod.check_rates(physics_rate, publish_rate, control_rate, rate_error)
    dt_ns = NS_PER_S / physics_rate
    if abs(dt_ns - round(dt_ns)) > 1e-6:
        raise ConfigurationError(f"parameter 'physics_rate' = {physics_rate!r}: the step "
                                 f"must be a whole number of nanoseconds")
    num("duration", 0.0)
    num("command_timeout", 0.0, True)
    num("command_max_age", 0.0)
    ns = p["namespace"]
    if not isinstance(ns, str):
        raise ConfigurationError(f"parameter 'namespace' = {ns!r}: expected a string")
    for k in ("safe_command.throttle", "safe_command.brake", "safe_command.clutch"):
        v = num(k)
        if not 0.0 <= v <= 1.0:
            raise ConfigurationError(f"parameter '{k}' = {v!r}: must be in [0, 1]")
    num("safe_command.gear", integer=True)
    num("exit_ack_timeout", 0.0)
    pacing = {"lockstep_resend": num("lockstep_resend", 0.0, True), "lockstep_timeout": num("lockstep_timeout", 0.0),
              "max_catch_up": num("max_catch_up", 0.0, True),
              "qos_depth": num("qos_depth", 0, integer=True) or (REALTIME_DEPTH if mode == "realtime" else PACED_DEPTH)}
    choice("executor", ("events", "single"))
    if not isinstance(p["publish_thread"], bool):
        raise ConfigurationError(f"parameter 'publish_thread' = {p['publish_thread']!r}: expected true or false")
    choice("on_model_error", ("pause", "exit"))
    noise = noise_config(p)
    try:
        interface = command_interfaces.configure(p, mode)
    except command_interfaces.InterfaceConfigError as e:
        raise ConfigurationError(str(e)) from None
    cfg = NodeConfig(
        p=p, scenario=scenario, terrain=scenario.terrain() if scenario is not None else None,
        mode=mode, integrator=integrator, physics_rate=physics_rate, publish_rate=publish_rate,
        control_rate=control_rate, diagnostics_rate=diagnostics_rate, real_time_factor=real_time_factor,
        ns="/" + ns.strip("/") if ns.strip("/") else "", frame_prefix=str(p["frame_prefix"]), **pacing,
        interface=interface, noise=noise)
    return cfg


# The session (and with it the physics: numpy, numba, scipy) is imported when used, not
# with this module: the node joins the ROS graph first and loads the physics meanwhile.

def noise_config(p):
    """The sensor noise of the parameters ``noise.*``, or None when it is all off."""
    from ..sim.noise import NoiseConfig

    kw = {"seed": p["noise.seed"], "wheel_speed_resolution": p["noise.wheel_speed_resolution"]}
    for name in NOISE_PARAMETERS:
        if name.startswith(("noise.imu.", "noise.odom.")):
            kw[name.rsplit(".", 1)[1]] = list(p[name]) if not isinstance(p[name], (int, float)) else p[name]
    try:
        cfg = NoiseConfig(**kw)
    except (ValueError, TypeError) as e:
        raise ConfigurationError(str(e).replace("noise field '", "parameter 'noise.")) from None
    return cfg if cfg.enabled else None


def safe_command(p):
    from ..sim.session import SafeCommand

    gear = int(p["safe_command.gear"])
    swa = float(p["safe_command.steering_wheel_angle"])
    return SafeCommand(float(p["safe_command.throttle"]), float(p["safe_command.brake"]),
                       float(p["safe_command.clutch"]), None if gear == KEEP_GEAR else gear,
                       None if math.isnan(swa) else swa)


def initial(p):
    from ..sim.session import Initial

    return Initial(*(float(p[f"initial.{k}"]) for k in ("x", "y", "yaw", "speed")), int(p["initial.gear"]))


def session_config(cfg):
    from ..sim.session import SessionConfig

    p = cfg.p
    return SessionConfig(physics_rate=cfg.physics_rate, publish_rate=cfg.publish_rate,
                         control_rate=cfg.control_rate, mode=cfg.mode, duration=float(p["duration"]),
                         command_timeout=float(p["command_timeout"]), safe_command=safe_command(p),
                         on_model_error=p["on_model_error"], command_max_age=float(p["command_max_age"]))


def check_update(params):
    """None if the parameter changes may be applied, else the reason they may not."""
    for prm in params:
        if prm.name in STATIC:
            return f"'{prm.name}' is read at start-up only; restart the node"
        v = prm.value
        if prm.name.startswith(("initial.", "safe_command.")) or prm.name in ("command_timeout", "duration",
                                                                             "real_time_factor", "command_max_age"):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                return f"'{prm.name}' = {v!r}: expected a number"
            if prm.name == "command_timeout" and not v > 0:
                return "command_timeout must be > 0"
            if prm.name == "command_max_age" and not v >= 0:
                return "command_max_age must be >= 0"
            if prm.name == "real_time_factor" and not v > 0:
                return "real_time_factor must be > 0"
        if prm.name in ("lockstep_timeout", "exit_ack_timeout") and (
                isinstance(prm.value, bool) or not isinstance(prm.value, (int, float)) or not prm.value >= 0):
            return f"'{prm.name}' = {prm.value!r}: expected a number >= 0"
    return None
