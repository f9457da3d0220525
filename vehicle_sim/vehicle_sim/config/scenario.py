"""Scenario files: what to simulate, from where, with which driver, for how long.

A scenario is a YAML mapping (every field but ``vehicle`` is optional)::

    name: paper_turn                  # default: the file's stem
    description: "free text"
    vehicle: paper_double_wishbone    # a shipped vehicle name, or a YAML path relative to
                                      # this file (or absolute)
    initial:                          # the car settles at static equilibrium (ride height)
      x: 0.0                          #   m, CG in odom
      y: 0.0
      yaw: 0.0                        #   rad (or yaw_deg: degrees)
      speed: 0.0                      #   m/s along the heading, wheels rolling; or
                                      #   {power_balance: {throttle: 0.9}}: the steady
                                      #   straight-line speed in `gear` at that throttle,
                                      #   solved from the power balance on this road
                                      #   (vehicle_sim.core.equilibrium.straight_line_speed)
      gear: 0                         #   -1, 0 (neutral), 1..n; in gear: clutch locked
    road:                             # vehicle_sim.config.road (fields and grid files)
      terrain: plane                  #   plane | grid
      height: 0.0                     #   plane: z = height + slope[0] x + slope[1] y
      slope: [0.0, 0.0]
      file: heights.npz               #   grid: height grid file (relative to this file)
      friction: 1.0
      friction_patches: [[x0, x1, y0, y1, mu], ...]
    driver:                           # vehicle_sim.config.driver.make_driver; or
      type: paper                     #   type: external (or null): no driver process
      ...                             #   the parameters of that driver type
    duration: 60.0                    # s of simulation time; null = run until stopped
    mode: lockstep                    # realtime | fast | lockstep
    real_time_factor: 1.0             # realtime mode: sim seconds per wall second
    rates: {physics: 1000, publish: 100, control: 100, diagnostics: 2}   # Hz
    integrator: rk4                   # rk4 | euler | semi_implicit_euler
    namespace: /vehicle
    command_timeout: 0.5              # s (simulation time) without a valid command
    command_max_age: 0.5              # s (simulation time) a command's stamp may lag (older, or ahead: rejected)
    safe_command:                     # applied after command_timeout (null = keep last)
      {throttle: 0.0, brake: 0.5, clutch: 1.0, gear: null, steering_wheel_angle: null}
    record:                           # for the recorder (vehicle_sim.recorder), if installed
      topics: [odom, tire_states, powertrain_state]   # relative names are in the namespace
      output: bags/paper_turn.mcap    # relative to the current directory

Every error raised (:class:`ScenarioError`, a ``ConfigError``) names the file, the field
and the value, in the one format of config/schema.py.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

from .schema import MISSING, Checker, ConfigError

MODES = ("realtime", "fast", "lockstep")
INTEGRATORS = ("rk4", "euler", "semi_implicit_euler")
_PACKAGE = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
VEHICLE_DIR = os.path.join(_PACKAGE, "vehicles")
#: Where the repository's shipped scenarios live (``<repo>/scenarios``), when run from a checkout.
SCENARIO_DIR = os.path.join(os.path.dirname(os.path.dirname(_PACKAGE)),
                            "scenarios")

DEFAULT_SAFE_COMMAND = {"throttle": 0.0, "brake": 0.5, "clutch": 1.0, "gear": None,
                        "steering_wheel_angle": None}
DEFAULT_RATES = {"physics": 1000.0, "publish": 100.0, "control": None, "diagnostics": 2.0}
DEFAULT_TOPICS = ["odom", "pose", "tire_states", "suspension_state", "powertrain_state", "steering_state", "imu",
                  "joint_states", "diagnostics", "command", "/tf", "/tf_static", "/clock"]


class ScenarioError(ConfigError):
    """A scenario is invalid; the message names the file, field and value."""


@dataclass
class Initial:
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    speed: float = 0.0
    gear: int = 0
    #: how ``speed`` was obtained when the file did not give a number (the power balance)
    speed_from: dict | None = None


@dataclass
class Scenario:
    path: str                           # the scenario file ("<dict>" when built from a mapping)
    name: str
    vehicle: str                        # absolute path of the vehicle YAML
    description: str = ""
    initial: Initial = field(default_factory=Initial)
    road: dict = field(default_factory=dict)
    driver: dict | None = None
    duration: float | None = None
    mode: str = "realtime"
    real_time_factor: float = 1.0
    physics_rate: float = 1000.0
    publish_rate: float = 100.0
    control_rate: float = 100.0
    diagnostics_rate: float = 2.0
    integrator: str = "rk4"
    namespace: str = "/vehicle"
    command_timeout: float = 0.5
    command_max_age: float = 0.5
    safe_command: dict = field(default_factory=lambda: dict(DEFAULT_SAFE_COMMAND))
    record_topics: list = field(default_factory=list)
    record_output: str | None = None
    raw: dict = field(default_factory=dict)

    @property
    def base_dir(self):
        return os.path.dirname(os.path.abspath(self.path)) if self.path != "<dict>" else os.getcwd()

    def terrain(self):
        """The packed terrain array of ``road`` (vehicle_sim.config.road)."""
        from . import road

        return road.from_dict(self.road, self.base_dir, ck=Checker(self.path, error=ScenarioError))

    def make_driver(self):
        """The driver (vehicle_sim.drivers) of this scenario, or None for external."""
        if not self.driver or self.driver.get("type") in (None, "external"):
            return None
        from .driver import make_driver

        start = (self.initial.x, self.initial.y, self.initial.yaw)
        return make_driver(self.driver, start, ck=Checker(self.path, error=ScenarioError))

    @property
    def has_driver(self):
        return bool(self.driver) and self.driver.get("type") not in (None, "external")


def resolve_vehicle(value, base_dir, where="vehicle", ck=None):
    """A vehicle reference: a shipped vehicle name or a path (relative to ``base_dir``).
    Errors name the field ``where`` of the input of ``ck`` (default: no file)."""
    ck = ck or Checker(None, error=ScenarioError)
    if not isinstance(value, str) or not value:
        ck.fail(where, value, "expected a shipped vehicle name or a file path")
    candidates = []
    if os.sep in value or value.endswith((".yaml", ".yml")):
        candidates.append(value if os.path.isabs(value) else os.path.join(base_dir, value))
    else:
        candidates.append(os.path.join(VEHICLE_DIR, value + ".yaml"))
        candidates.append(os.path.join(base_dir, value + ".yaml"))
    for c in candidates:
        if os.path.isfile(c):
            return os.path.abspath(c)
    shipped = sorted(f[:-5] for f in os.listdir(VEHICLE_DIR) if f.endswith(".yaml"))
    ck.fail(where, value, f"no such vehicle file (looked for {', '.join(candidates)}; "
                          f"shipped vehicles: {', '.join(shipped)})")


def resolve_scenario_path(value):
    """A scenario file path, or the name of a shipped scenario (``scenarios/NAME.yaml``)."""
    if os.path.isfile(value):
        return os.path.abspath(value)
    c = os.path.join(SCENARIO_DIR, value if value.endswith((".yaml", ".yml")) else value + ".yaml")
    if os.path.isfile(c):
        return c
    return os.path.abspath(value)       # load() reports that it does not exist


def load(path, solve_power_balance=True) -> Scenario:
    """Load and validate a scenario file. ``solve_power_balance`` False: an initial speed
    given by the power balance is left unsolved (NaN; ``initial.speed_from['solved']``
    False), for a process that never uses it (the driver node: the solve builds the
    vehicle model, 1.5-2 s of its start-up)."""
    from .files import read_yaml

    path = resolve_scenario_path(os.fspath(path))
    return from_dict(read_yaml(path, "scenario file", ScenarioError), path, solve_power_balance)


TOP_FIELDS = {"name", "description", "vehicle", "initial", "road", "driver", "duration", "mode",
              "real_time_factor", "rates", "integrator", "namespace", "command_timeout",
              "command_max_age", "safe_command", "record"}


def from_dict(raw, path="<dict>", solve_power_balance=True) -> Scenario:
    """Validate a scenario mapping (``path`` is used in messages and for relative paths;
    ``solve_power_balance``: see ``load``)."""
    from . import road

    ck = Checker(path, error=ScenarioError)
    raw = ck.mapping(raw, "", none_ok=True)
    if not raw:
        ck.fail_input("empty scenario (at least 'vehicle' is needed)")
    if "vehicles" in raw:
        ck.fail("vehicles", "[...]", "a scenario with several vehicles: load it with vehicle_sim.config.fleet "
                                     "(vsim launch does)")
    ck.no_unknown(raw, TOP_FIELDS, "")
    base_dir = os.path.dirname(os.path.abspath(path)) if path != "<dict>" else os.getcwd()
    if "vehicle" not in raw:
        ck.fail("vehicle", MISSING, "missing required field")
    stem = os.path.splitext(os.path.basename(path))[0] if path != "<dict>" else "scenario"
    sc = Scenario(path=path, name=ck.get(raw, "name", "", "string", default=stem),
                  vehicle=resolve_vehicle(raw["vehicle"], base_dir, "vehicle", ck), raw=raw)
    sc.description = ck.get(raw, "description", "", "string", default="")

    balance = _initial(sc, ck, raw)
    sc.road = dict(ck.mapping(raw.get("road"), "road", none_ok=True))
    road.check(ck, sc.road, "road", base_dir)
    if balance is not None:
        _solve_power_balance(sc, balance, ck, solve_power_balance)

    drv = ck.get(raw, "driver", "", "mapping", default=None, none_ok=True)
    if drv is not None:
        if "type" not in drv:
            ck.fail("driver.type", MISSING, "missing required field (a driver type, or external)")
        sc.driver = dict(drv)

    sc.duration = ck.get(raw, "duration", "", "number", default=None, none_ok=True, lo=0.0, lo_open=True)
    sc.mode = ck.get(raw, "mode", "", "choice", default="realtime", options=MODES)
    sc.real_time_factor = ck.get(raw, "real_time_factor", "", "number", default=1.0, lo=0.0, lo_open=True)
    rates = dict(DEFAULT_RATES)
    r = ck.section(raw, "rates", "", set(DEFAULT_RATES), default={}, none_ok=True)
    for k in r:
        rates[k] = ck.get(r, k, "rates", "number", lo=0.0, lo_open=True)
    sc.physics_rate, sc.publish_rate = rates["physics"], rates["publish"]
    sc.control_rate = rates["control"] if rates["control"] is not None else sc.publish_rate
    sc.diagnostics_rate = rates["diagnostics"]
    check_rates(sc.physics_rate, sc.publish_rate, sc.control_rate, ck.fail)
    sc.integrator = ck.get(raw, "integrator", "", "choice", default="rk4", options=INTEGRATORS)
    ns = ck.get(raw, "namespace", "", "string", default="/vehicle")
    sc.namespace = ns if ns.startswith("/") else "/" + ns
    sc.command_timeout = ck.get(raw, "command_timeout", "", "number", default=0.5, lo=0.0, lo_open=True)
    sc.command_max_age = ck.get(raw, "command_max_age", "", "number", default=0.5, lo=0.0)
    sc.safe_command = _safe_command(ck, raw)
    _record(sc, ck, raw)

    if sc.has_driver:
        sc.make_driver()        # validates the driver's parameters (names field and value)
    return sc


def _initial(sc, ck, raw):
    """``initial`` into ``sc.initial``; returns the power-balance request of
    ``initial.speed`` (None when the speed is a number)."""
    ini = ck.section(raw, "initial", "", {"x", "y", "yaw", "yaw_deg", "speed", "gear"}, default={}, none_ok=True)
    if "yaw" in ini and "yaw_deg" in ini:
        ck.fail("initial", ini, "give yaw (rad) or yaw_deg, not both")
    yaw = ck.get(ini, "yaw", "initial", "number", default=0.0)
    if "yaw_deg" in ini:
        yaw = math.radians(ck.get(ini, "yaw_deg", "initial", "number"))
    speed = ini.get("speed", 0.0)
    balance = None
    if isinstance(speed, dict):
        ck.no_unknown(speed, {"power_balance"}, "initial.speed")
        where = "initial.speed.power_balance"
        b = ck.section(speed, "power_balance", "initial.speed", {"throttle"})
        balance = {"throttle": ck.get(b, "throttle", where, "number", lo=0.0, hi=1.0)}
        speed = 0.0
    sc.initial = Initial(ck.get(ini, "x", "initial", "number", default=0.0),
                         ck.get(ini, "y", "initial", "number", default=0.0), yaw,
                         ck.number(speed, "initial.speed", lo=0.0),
                         ck.get(ini, "gear", "initial", "integer", default=0, lo=-1, hi=9))
    return balance


def _safe_command(ck, raw):
    safe = dict(DEFAULT_SAFE_COMMAND)
    s = ck.section(raw, "safe_command", "", set(DEFAULT_SAFE_COMMAND), default={}, none_ok=True)
    for k in s:
        if k == "gear":
            safe[k] = ck.get(s, k, "safe_command", "integer", none_ok=True, lo=-1, hi=9)
        elif k == "steering_wheel_angle":
            safe[k] = ck.get(s, k, "safe_command", "number", none_ok=True)
        else:
            safe[k] = ck.get(s, k, "safe_command", "fraction")
    return safe


def _record(sc, ck, raw):
    rec = raw.get("record")
    if isinstance(rec, list):
        rec = {"topics": rec}
    rec = ck.mapping(rec, "record", none_ok=True)
    ck.no_unknown(rec, {"topics", "output"}, "record")
    topics = rec.get("topics", [])
    if topics == "all":
        topics = list(DEFAULT_TOPICS)
    if not isinstance(topics, list) or not all(isinstance(t, str) and t for t in topics):
        ck.fail("record.topics", topics, "expected a list of topic names (or 'all')")
    sc.record_topics = list(topics)
    if rec.get("output") is not None:
        sc.record_output = ck.string(rec["output"], "record.output")


def power_balance(sc, gear, throttle):
    """The power balance of steady straight-line driving for this scenario's vehicle
    and road at its start point, in ``gear`` at ``throttle``
    (vehicle_sim.core.equilibrium.straight_line_speed; its errors propagate)."""
    from ..config import vehicle as C
    from ..core.equilibrium import straight_line_speed
    from ..core.model import VehicleModel

    model = VehicleModel(C.load_vehicle(sc.vehicle), terrain=sc.terrain())
    return straight_line_speed(model, gear, throttle, x=sc.initial.x, y=sc.initial.y)


def _solve_power_balance(sc, balance, ck, solve=True):
    """initial.speed from the power balance of steady straight-line driving (``solve``
    False: the request checked, the speed left NaN; see ``load``)."""
    if sc.initial.gear < 1:
        ck.fail("initial.gear", sc.raw["initial"].get("gear", 0), "the power balance needs a forward gear")
    if not solve:
        sc.initial.speed = math.nan
        sc.initial.speed_from = dict(balance, gear=sc.initial.gear, solved=False)
        return
    from ..core.model import ModelError     # (here: without the solve, no numba or scipy to import)

    try:
        r = power_balance(sc, sc.initial.gear, balance["throttle"])
    except ScenarioError:
        raise
    except ConfigError as e:
        ck.fail("vehicle", sc.raw["vehicle"], f"invalid vehicle: {e}")
    except (ValueError, ModelError) as e:
        ck.fail("initial.speed.power_balance", sc.raw["initial"]["speed"]["power_balance"], str(e))
    sc.initial.speed = float(r["speed"])
    sc.initial.speed_from = dict(balance, gear=sc.initial.gear, **{k: (bool(v) if k == "rev_limited" else float(v))
                                                                   for k, v in r.items()})


def check_rates(physics, publish, control, fail):
    """Publish and control periods must be whole numbers of physics steps;
    ``fail(field, value, why)`` reports one that is not."""
    for name, r in (("rates.publish", publish), ("rates.control", control)):
        ratio = physics / r
        if not (r <= physics and abs(ratio - round(ratio)) <= 1e-9):
            fail(name, r, f"must divide the physics rate {physics:g} Hz into a whole number of steps")


def shipped_scenarios():
    """Names of the scenarios in the repository's scenarios/ directory."""
    if not os.path.isdir(SCENARIO_DIR):
        return []
    return sorted(f[:-5] for f in os.listdir(SCENARIO_DIR) if f.endswith(".yaml"))
