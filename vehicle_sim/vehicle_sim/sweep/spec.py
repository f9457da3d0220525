"""Sweep files: what to vary, how, and what to measure (the schema is docs/sweeps.md).

    name: arb_split                    # default: the file's stem
    description: "free text"
    base:                              # what one run is: exactly one of
      scenario: step_steer             #   a scenario (shipped name or path relative to this file)
      duration: 4.0                    #     optional, s of simulation time (else the scenario's)
      controller:                      #     optional: the user's controller in the ROS graph
        command: [python3, my_controller.py]
      # procedure: iso4138             #   a proving-ground procedure (vehicle_sim.proving), or
      #                                #   module:function, or file.py:function (relative to this file)
      # function: runs.py:run          #   a user function(params, seed) -> {metric: value}
      # vehicle: paper_double_wishbone #   for procedure and function bases
      # params: {speed: 20.0}          #   keyword arguments of the procedure / function
    design: {method: grid}             # grid | zip | random | monte_carlo | latin_hypercube;
                                       #   samples: N for the sampling methods
    seed: 1                            # each run's seed derives from it and the run's index
    parameters:                        # dotted path (vehicle_sim.sweep.paths) or a free name
      vehicle.front.anti_roll_bar.stiffness: {values: [200, 400, 800]}
      scenario.road.friction: {distribution: {uniform: [0.6, 1.0]}}
      share: {range: {start: 0.3, stop: 0.8, num: 6}}
    set:                               # derived assignments: path -> expression
      vehicle.rear.anti_roll_bar.stiffness: "base * (1 - share) / 0.286"
    channels:                          # derived channels: name -> expression of channels
      sideslip: "atan2(lateral_speed, speed)"
    metrics:                           # name -> statistic of a channel, or a procedure value
      peak_ay: {channel: lateral_acceleration, stat: max, abs: true, after: 2.0}
    series: {channels: [t, yaw_rate], every: 1}   # optional per-run time series
    timeout: 60                        # s of wall time per run (default 300)
    retries: 2                         # re-runs of a run whose worker died

Every error (:class:`SweepError`) names the file, the field and the value, like the
scenario and vehicle files' errors.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass, field

from . import paths as P
from .expr import Expression, ExpressionError

METHODS = ("grid", "zip", "random", "monte_carlo", "latin_hypercube")
SAMPLING = ("random", "monte_carlo", "latin_hypercube")
DISTRIBUTIONS = ("uniform", "log_uniform", "normal", "triangular", "choice")
TOP_FIELDS = {"name", "description", "base", "design", "seed", "parameters", "set", "channels", "metrics",
              "series", "timeout", "retries"}
BASE_KINDS = ("scenario", "procedure", "function")
RESERVED_COLUMNS = {"index", "seed", "status", "error", "wall_time", "cpu_time", "worker", "attempts", "session"}


class SweepError(ValueError):
    """A sweep file is invalid; the message names the file, the field and the value."""


@dataclass
class Parameter:
    name: str                        # the column name: a dotted path or a free name
    path: str | None                 # where it is set (None: a free name for `set:` expressions)
    values: list | None = None       # grid / zip, or the choices of a sampled parameter
    distribution: tuple | None = None   # (kind, args) for the sampling methods


@dataclass
class Base:
    kind: str                        # scenario | procedure | function
    ref: str                         # scenario path, procedure name / reference, function reference
    duration: float | None = None
    vehicle: str | None = None       # procedure / function bases
    params: dict = field(default_factory=dict)
    controller: dict | None = None   # {command: [...], wait_for: [...], record: [...], connect_timeout}
    source: str | None = None        # the text of a file.py reference (shipped to the workers)


@dataclass
class Sweep:
    path: str
    name: str
    base: Base
    method: str
    samples: int | None
    seed: int
    parameters: list
    set: dict                        # path -> Expression
    channels: dict                   # name -> Expression
    metrics: dict                    # name -> dict (validated by vehicle_sim.sweep.metrics)
    series: dict | None
    timeout: float
    retries: int
    description: str = ""
    raw: dict = field(default_factory=dict)

    @property
    def base_dir(self):
        return os.path.dirname(os.path.abspath(self.path)) if self.path != "<dict>" else os.getcwd()

    def digest(self):
        """A hash of what decides the runs and their results (for --resume): the sweep
        file, and the text of the files its base names (scenario, vehicle, function)."""
        h = hashlib.sha256(json.dumps(self.raw, sort_keys=True, default=str).encode())
        h.update((self.base.source or "").encode())
        files = [self.base.vehicle]
        if self.base.kind == "scenario":
            from ..config import scenario as S
            from .variant import scenario_mapping

            files.append(self.base.ref)
            try:
                files.append(S.resolve_vehicle(scenario_mapping(self.base.ref).get("vehicle"),
                                               os.path.dirname(self.base.ref), self.base.ref))
            except (S.ScenarioError, AttributeError):
                pass            # the run reports the scenario's error
        for f in files:
            if f and os.path.isfile(f):
                with open(f, "rb") as fh:
                    h.update(fh.read())
        return h.hexdigest()[:16]

    @property
    def columns(self):
        """The varied columns of runs.parquet: the parameters, then the ``set:`` paths."""
        return [p.name for p in self.parameters] + [k for k in self.set if k not in self.param_names]

    @property
    def param_names(self):
        return [p.name for p in self.parameters]


class _Check:
    def __init__(self, path):
        self.path = path

    def fail(self, where, value, why):
        raise SweepError(f"{self.path}: {where}: {value!r}: {why}")

    def mapping(self, v, where, required=False):
        if v is None and not required:
            return {}
        if not isinstance(v, dict):
            self.fail(where, v, "expected a mapping")
        return v

    def no_unknown(self, d, allowed, where):
        for k in d:
            if k not in allowed:
                raise SweepError(f"{self.path}: {where}: unknown field '{k}' (allowed: {', '.join(sorted(allowed))})")

    def number(self, v, where, lo=None, lo_open=False):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail(where, v, "expected a finite number")
        if lo is not None and (v < lo or (lo_open and v == lo)):
            self.fail(where, v, f"must be {'>' if lo_open else '>='} {lo:g}")
        return float(v)

    def integer(self, v, where, lo=None):
        if isinstance(v, bool) or not isinstance(v, int):
            self.fail(where, v, "expected an integer")
        if lo is not None and v < lo:
            self.fail(where, v, f"must be >= {lo}")
        return int(v)

    def string(self, v, where):
        if not isinstance(v, str) or not v:
            self.fail(where, v, "expected a non-empty string")
        return v


def load(path) -> Sweep:
    """Load and validate a sweep file."""
    from ..config.files import read_yaml

    path = os.path.abspath(os.fspath(path))
    return from_dict(read_yaml(path, "sweep file", SweepError), path)


def from_dict(raw, path="<dict>") -> Sweep:
    """Validate a sweep mapping (``path`` is used in messages and for relative paths)."""
    ck = _Check(path)
    raw = ck.mapping(raw, "(top level)", required=True)
    ck.no_unknown(raw, TOP_FIELDS, "(top level)")
    base_dir = os.path.dirname(os.path.abspath(path)) if path != "<dict>" else os.getcwd()
    stem = os.path.splitext(os.path.basename(path))[0] if path != "<dict>" else "sweep"
    for k in ("base", "parameters", "metrics"):
        if k not in raw:
            raise SweepError(f"{path}: missing field '{k}'")
    base = _base(ck, raw["base"], base_dir)

    design = ck.mapping(raw.get("design"), "design")
    ck.no_unknown(design, {"method", "samples"}, "design")
    method = design.get("method", "grid")
    if method not in METHODS:
        ck.fail("design.method", method, f"expected one of {', '.join(METHODS)}")
    samples = None
    if method in SAMPLING:
        if "samples" not in design:
            ck.fail("design", design, f"method {method} needs 'samples' (the number of runs)")
        samples = ck.integer(design["samples"], "design.samples", lo=1)
    elif "samples" in design:
        ck.fail("design.samples", design["samples"], f"method {method} takes no 'samples' (the values decide the runs)")
    seed = ck.integer(raw.get("seed", 0), "seed", lo=0)

    params = [_parameter(ck, name, spec, method) for name, spec in
              ck.mapping(raw["parameters"], "parameters", required=True).items()]
    if not params:
        ck.fail("parameters", raw["parameters"], "expected at least one parameter")
    if method == "zip" and len({len(p.values) for p in params}) > 1:
        ck.fail("parameters", {p.name: len(p.values) for p in params}, "zip needs lists of equal length")
    free = {p.name for p in params if p.path is None}

    sets = {}
    for k, text in ck.mapping(raw.get("set"), "set").items():
        _path(ck, k, f"set.{k}")
        try:
            e = Expression(text)
        except ExpressionError as err:
            ck.fail(f"set.{k}", text, str(err))
        unknown = e.names - free - {"base"}
        if unknown:
            ck.fail(f"set.{k}", text, f"unknown name(s) {', '.join(sorted(unknown))} (free parameters: "
                                      f"{', '.join(sorted(free)) or 'none'}; and base)")
        sets[k] = e
    unused = free - set().union(*[e.names for e in sets.values()]) if sets else free
    if unused:
        ck.fail("parameters", sorted(unused), "free parameters (not dotted paths) must be used in 'set:'")

    channels = {}
    for k, text in ck.mapping(raw.get("channels"), "channels").items():
        if not isinstance(k, str) or not k.isidentifier():
            ck.fail("channels", k, "a channel name must be an identifier")
        try:
            channels[k] = Expression(text)
        except ExpressionError as err:
            ck.fail(f"channels.{k}", text, str(err))

    from .metrics import MetricError, check_metric

    metrics = {}
    for k, m in ck.mapping(raw["metrics"], "metrics", required=True).items():
        if not isinstance(k, str) or not k or k in RESERVED_COLUMNS or k in {p.name for p in params} | set(sets):
            ck.fail("metrics", k, f"a metric name must be new (not one of {', '.join(sorted(RESERVED_COLUMNS))} "
                                  "nor a parameter)")
        try:
            metrics[k] = check_metric(m, base.kind, set(channels))
        except MetricError as err:
            ck.fail(f"metrics.{k}", m, str(err))
    if not metrics:
        ck.fail("metrics", raw["metrics"], "expected at least one metric")

    series = raw.get("series")
    if series is True:
        series = {}
    if series is not None and series is not False:
        series = ck.mapping(series, "series", required=True)
        ck.no_unknown(series, {"channels", "every"}, "series")
        ch = series.get("channels")
        if ch is not None and (not isinstance(ch, list) or not all(isinstance(c, str) for c in ch)):
            ck.fail("series.channels", ch, "expected a list of channel names")
        series = {"channels": ch, "every": ck.integer(series.get("every", 1), "series.every", lo=1)}
    else:
        series = None

    sw = Sweep(path=path, name=ck.string(raw.get("name", stem), "name"), base=base, method=method, samples=samples,
               seed=seed, parameters=params, set=sets, channels=channels, metrics=metrics, series=series,
               timeout=ck.number(raw.get("timeout", 300.0), "timeout", lo=0.0, lo_open=True),
               retries=ck.integer(raw.get("retries", 2), "retries", lo=0),
               description=str(raw.get("description", "")), raw=raw)
    for p in params:
        if p.path is not None and p.path in sets:
            ck.fail(f"set.{p.path}", sets[p.path].text, "this path is already a parameter")
    return sw


def _base(ck, b, base_dir):
    b = ck.mapping(b, "base", required=True)
    kinds = [k for k in BASE_KINDS if k in b]
    if len(kinds) != 1:
        ck.fail("base", b, f"expected exactly one of {', '.join(BASE_KINDS)}")
    kind = kinds[0]
    allowed = {"scenario": {"scenario", "duration", "controller"},
               "procedure": {"procedure", "vehicle", "params"},
               "function": {"function", "vehicle", "params"}}[kind]
    ck.no_unknown(b, allowed, "base")
    ref = ck.string(b[kind], f"base.{kind}")
    base = Base(kind=kind, ref=ref)
    if kind == "scenario":
        from ..config import scenario as S

        cand = ref if os.path.isabs(ref) else os.path.join(base_dir, ref)
        base.ref = cand if os.path.isfile(cand) else S.resolve_scenario_path(ref)
        if not os.path.isfile(base.ref):
            ck.fail("base.scenario", ref, f"no such scenario file (relative to {base_dir}) nor shipped scenario "
                                          f"({', '.join(S.shipped_scenarios())})")
        if b.get("duration") is not None:
            base.duration = ck.number(b["duration"], "base.duration", lo=0.0, lo_open=True)
        if b.get("controller") is not None:
            base.controller = _controller(ck, b["controller"], base_dir)
        return base
    base.params = dict(ck.mapping(b.get("params"), "base.params"))
    if b.get("vehicle") is not None:
        from ..config import scenario as S

        try:
            base.vehicle = S.resolve_vehicle(b["vehicle"], base_dir, f"{ck.path}: base.vehicle")
        except S.ScenarioError as e:
            raise SweepError(str(e)) from None
    elif kind == "procedure":
        ck.fail("base", b, "a procedure base needs 'vehicle'")
    mod, sep, fn = ref.rpartition(":")
    if kind == "function" and not sep:
        ck.fail("base.function", ref, "expected module:function or file.py:function")
    if sep and mod.endswith(".py"):
        f = mod if os.path.isabs(mod) else os.path.join(base_dir, mod)
        try:
            with open(f) as fh:
                base.source = fh.read()
        except OSError as e:
            ck.fail(f"base.{kind}", ref, f"cannot read {f}: {e.strerror}")
        base.ref = f"{os.path.abspath(f)}:{fn}"
    return base


def _controller(ck, c, base_dir):
    c = ck.mapping(c, "base.controller", required=True)
    ck.no_unknown(c, {"command", "wait_for", "record", "connect_timeout"}, "base.controller")
    cmd = c.get("command")
    if isinstance(cmd, str):
        cmd = cmd.split()
    if not isinstance(cmd, list) or not cmd or not all(isinstance(a, str) for a in cmd):
        ck.fail("base.controller.command", cmd, "expected the controller's command line (a list of strings)")
    cmd = [os.path.join(base_dir, a) if not os.path.isabs(a) and a.endswith(".py") and
           os.path.isfile(os.path.join(base_dir, a)) else a for a in cmd]
    waits = c.get("wait_for", [])
    if not isinstance(waits, list) or not all(isinstance(w, str) for w in waits):
        ck.fail("base.controller.wait_for", waits, "expected a list of TOPIC[@NODE]")
    rec = c.get("record", ["odom", "imu", "command", "tire_states"])
    if not isinstance(rec, list) or not all(isinstance(t, str) for t in rec):
        ck.fail("base.controller.record", rec, "expected a list of topic names")
    return {"command": cmd, "wait_for": waits, "record": rec,
            "connect_timeout": ck.number(c.get("connect_timeout", 60.0), "base.controller.connect_timeout", lo=0.0,
                                         lo_open=True)}


def _path(ck, name, where):
    try:
        P.parse(name)
    except P.PathError as e:
        ck.fail(where, name, str(e))


def _parameter(ck, name, spec, method):
    where = f"parameters.{name}"
    if not isinstance(name, str) or not name:
        ck.fail("parameters", name, "expected a dotted path or a name")
    if name in RESERVED_COLUMNS:
        ck.fail("parameters", name, f"reserved column name ({', '.join(sorted(RESERVED_COLUMNS))})")
    path = None
    if "." in name or "[" in name:
        _path(ck, name, where)
        path = name
    elif not name.isidentifier():
        ck.fail("parameters", name, "a free parameter's name must be an identifier (or give a dotted path)")
    if not isinstance(spec, dict):
        spec = {"values": spec} if isinstance(spec, list) else ck.fail(where, spec, "expected a mapping")
    ck.no_unknown(spec, {"values", "range", "distribution"}, where)
    given = [k for k in ("values", "range", "distribution") if k in spec]
    if len(given) != 1:
        ck.fail(where, spec, "give exactly one of values, range, distribution")
    p = Parameter(name=name, path=path)
    if "values" in spec:
        v = spec["values"]
        if not isinstance(v, list) or not v:
            ck.fail(f"{where}.values", v, "expected a non-empty list")
        for i, x in enumerate(v):
            if isinstance(x, (dict, list)) or x is None:
                ck.fail(f"{where}.values[{i}]", x, "expected a number, a string or a boolean")
        p.values = list(v)
    elif "range" in spec:
        r = ck.mapping(spec["range"], f"{where}.range", required=True)
        ck.no_unknown(r, {"start", "stop", "num"}, f"{where}.range")
        for k in ("start", "stop", "num"):
            if k not in r:
                ck.fail(f"{where}.range", r, f"missing field '{k}'")
        a, b = ck.number(r["start"], f"{where}.range.start"), ck.number(r["stop"], f"{where}.range.stop")
        n = ck.integer(r["num"], f"{where}.range.num", lo=1)
        p.values = [a + (b - a) * i / (n - 1) for i in range(n)] if n > 1 else [a]
    else:
        if method not in SAMPLING:
            ck.fail(f"{where}.distribution", spec["distribution"],
                    f"method {method} needs values (a distribution needs random, monte_carlo or latin_hypercube)")
        p.distribution = _distribution(ck, spec["distribution"], f"{where}.distribution")
    return p


def _distribution(ck, d, where):
    d = ck.mapping(d, where, required=True)
    if len(d) != 1 or next(iter(d)) not in DISTRIBUTIONS:
        ck.fail(where, d, f"expected one of {', '.join(DISTRIBUTIONS)}, e.g. {{uniform: [0.6, 1.0]}}")
    (kind, a), = d.items()
    w = f"{where}.{kind}"
    if kind in ("uniform", "log_uniform"):
        if not isinstance(a, list) or len(a) != 2:
            ck.fail(w, a, "expected [low, high]")
        lo, hi = ck.number(a[0], f"{w}[0]"), ck.number(a[1], f"{w}[1]")
        if not lo < hi or (kind == "log_uniform" and lo <= 0):
            ck.fail(w, a, "expected low < high" + (" and low > 0" if kind == "log_uniform" else ""))
        return kind, (lo, hi)
    if kind == "triangular":
        if not isinstance(a, list) or len(a) != 3:
            ck.fail(w, a, "expected [low, mode, high]")
        lo, mode, hi = (ck.number(x, f"{w}[{i}]") for i, x in enumerate(a))
        if not lo <= mode <= hi or lo == hi:
            ck.fail(w, a, "expected low <= mode <= high, low < high")
        return kind, (lo, mode, hi)
    if kind == "normal":
        a = ck.mapping(a, w, required=True)
        ck.no_unknown(a, {"mean", "std", "low", "high"}, w)
        for k in ("mean", "std"):
            if k not in a:
                ck.fail(w, a, f"missing field '{k}'")
        mean, std = ck.number(a["mean"], f"{w}.mean"), ck.number(a["std"], f"{w}.std", lo=0.0, lo_open=True)
        lo = ck.number(a["low"], f"{w}.low") if "low" in a else -math.inf
        hi = ck.number(a["high"], f"{w}.high") if "high" in a else math.inf
        if not lo < hi:
            ck.fail(w, a, "expected low < high")
        return kind, (mean, std, lo, hi)
    if not isinstance(a, list) or not a:
        ck.fail(w, a, "expected a non-empty list of values")
    return kind, tuple(a)
