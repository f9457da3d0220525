"""One run, in whatever process executes it (a Dask worker, or this process): the
variant's inputs, the simulation, the metrics, and a status instead of an exception.

Statuses: ``ok``; ``invalid`` (the variant's files do not validate: the message names
the field and the value); ``model_error`` (the physics failed: vehicle_sim.core.model.
ModelError); ``timeout`` (the run exceeded the sweep's ``timeout`` of wall time);
``error`` (anything else the run raised, with its text); and, set by the runner,
``failed`` (the run killed its worker ``retries + 1`` times).

Each process keeps what it has loaded (base files, vehicles, compiled physics,
power-balance speeds) for the next run: a worker loads each vehicle once and then runs
many variants.
"""
from __future__ import annotations

import importlib
import importlib.util
import inspect
import os
import socket
import time
import traceback

import numpy as np

from . import metrics as M
from . import variant as V

OK, INVALID, MODEL_ERROR, TIMEOUT, ERROR, FAILED = "ok", "invalid", "model_error", "timeout", "error", "failed"
STATUSES = (OK, INVALID, MODEL_ERROR, TIMEOUT, ERROR, FAILED)

_sweeps: dict = {}           # digest -> Sweep (validated once per process)
_current: dict = {}          # run index -> wall-clock start (for the runner's watchdog)


class RunTimeout(Exception):
    pass


def sweep_of(job):
    """The Sweep of a job (``{"path", "raw", "digest"}``), validated once per process."""
    from .spec import from_dict

    sw = _sweeps.get(job["digest"])
    if sw is None:
        sw = _sweeps[job["digest"]] = from_dict(job["raw"], job["path"])
    return sw


def warm_up(job):
    """Load what every run of the job needs (the sweep, the base vehicle, the compiled
    physics) before the first run, so that a run's timeout and wall time measure the
    run; called on every worker as it starts (vehicle_sim.sweep.runner)."""
    try:
        sw = sweep_of(job)
        if sw.base.kind == "scenario":
            from ..sim.simulator import Simulator

            sc, vpath = V.scenario(sw, {})
            sim = Simulator(V.load_vehicle(vpath), terrain=sc.terrain(), dt=1.0 / sc.physics_rate,
                            integrator=sc.integrator)
            sim.step(1)
            sim.outputs()
        elif sw.base.kind == "function":
            resolve(sw.base.ref)
    except Exception:  # noqa: BLE001 -- a run reports the same problem with its own status
        pass


def current_runs():
    """{run index: seconds running} in this process (called by the runner on each worker)."""
    now = time.time()
    return {i: now - t0 for i, t0 in _current.items()}


def run(job, index, seed, assignments, attempt=0):
    """Run one variant; a dict with status, error, wall_time, worker, the metrics (NaN
    where undefined) and, when the sweep asks for them, the series."""
    sw = sweep_of(job)
    t0, c0 = time.monotonic(), time.thread_time()
    _current[index] = time.time()
    row = {"status": OK, "error": "", "metrics": {}, "series": None,
           "worker": f"{socket.gethostname()}:{os.getpid()}"}
    try:
        chans, values = _simulate(sw, index, seed, assignments, t0 + sw.timeout)
        row["metrics"], row["series"] = _measure(sw, chans, values, assignments, seed)
    except Exception as e:          # noqa: BLE001 -- every failure becomes the run's status
        row["status"], row["error"] = classify(e)
    finally:
        _current.pop(index, None)
    row["wall_time"] = time.monotonic() - t0
    row["cpu_time"] = time.thread_time() - c0          # this thread's CPU: the run's own work
    return row


def classify(e):
    """(status, error text) of an exception a run raised."""
    from ..config import scenario as S
    from ..config import vehicle as C
    from ..core.model import ModelError
    from ..drivers.base import DriverConfigError
    from .expr import ExpressionError
    from .paths import PathError

    from ..ros.sweep_graph import GraphModelError

    if isinstance(e, (RunTimeout, TimeoutError)):
        return TIMEOUT, str(e)
    if isinstance(e, GraphModelError):
        return MODEL_ERROR, str(e)
    if isinstance(e, (S.ScenarioError, C.ConfigError, DriverConfigError, PathError, ExpressionError)):
        return INVALID, str(e)
    if isinstance(e, ModelError):
        return MODEL_ERROR, str(e)
    tb = traceback.extract_tb(e.__traceback__)[-3:]
    where = "; ".join(f"{os.path.basename(f.filename)}:{f.lineno} in {f.name}" for f in tb)
    return ERROR, f"{type(e).__name__}: {e} (at {where})"


# ------------------------------------------------------------------------------- running

def _simulate(sw, index, seed, assignments, deadline):
    """(channels, values) of the run: channels name -> array, values name -> number."""
    b = sw.base
    if b.kind == "scenario":
        sc, vpath = V.scenario(sw, assignments)
        if b.controller is not None:
            from ..ros import sweep_graph

            return sweep_graph.run_variant(sc, vpath, b.controller, seed, deadline), {}
        return _scenario_channels(sw, sc, vpath, deadline), {}
    vehicle = None
    vpath = V.vehicle_file(sw, assignments)
    if vpath is not None:
        vehicle = V.load_vehicle(vpath)
    params = V.params(sw, assignments)
    fn = resolve(b.ref) if b.kind == "function" else procedure(b.ref)
    res = call(fn, vehicle=vehicle, params=params, seed=seed, deadline=deadline, index=index,
               as_kwargs=b.kind == "procedure")
    vals, chans = M.result_values(res)
    return chans, vals


class _Recorder:
    """on_step of run_offline: the extra channels, and the deadline."""

    def __init__(self, need, deadline):
        self.deadline = deadline
        self.outputs = bool(need & set(M.OUTPUT_CHANNELS))
        self.cols = {k: [] for k in ("lateral_speed",) + (M.OUTPUT_CHANNELS if self.outputs else ())}
        from ..core import readout

        self.RO = readout

    def __call__(self, sim, obs, cmd):
        if time.monotonic() > self.deadline:
            raise RunTimeout(f"the run exceeded its timeout at t = {sim.t:.3f} s of simulation time")
        c = self.cols
        c["lateral_speed"].append(obs.lateral_speed)
        if self.outputs:
            # Simulator.outputs()'s values, read from its flat vector (core/readout.py)
            # without building the dict, at the state with the period's command applied
            v, RO = sim.readout(), self.RO
            c["roll"].append(v[RO.O_ROLL])
            c["pitch"].append(v[RO.O_PITCH])
            c["longitudinal_acceleration"].append(v[RO.O_IMU_ACCELERATION])
            c["sliding_wheels"].append(sum(v[o + RO.W_SLIDING] > 0.5 for o in RO.CORNER_BLOCKS))
            c["engine_torque"].append(v[RO.O_ENGINE_TORQUE])
            c["max_friction_utilisation"].append(max(v[o + RO.W_FRICTION_UTILISATION] for o in RO.CORNER_BLOCKS))
            c["min_vertical_load"].append(min(v[o + RO.W_VERTICAL_LOAD] for o in RO.CORNER_BLOCKS))


def _scenario_channels(sw, sc, vpath, deadline):
    from ..sim.simulator import Simulator
    from ..testing.offline import run_offline

    sim = Simulator(V.load_vehicle(vpath), terrain=sc.terrain(), dt=1.0 / sc.physics_rate, integrator=sc.integrator)
    rec = _Recorder(M.channels_needed(sw), deadline)
    tr = run_offline(sc, duration=sc.duration, simulator=sim, on_step=rec)
    ch = {k: np.asarray(getattr(tr, k), float) for k in ("t", "x", "y", "yaw", "speed", "lateral_acceleration",
                                                         "yaw_rate", "engine_speed", "gear", "path_error")}
    for k in ("throttle", "brake", "clutch", "steering_wheel_angle"):
        ch[k] = np.array([getattr(c, k) for c in tr.commands], float)
    ch["command_gear"] = np.array([c.gear for c in tr.commands], float)
    ch.update({k: np.asarray(v, float) for k, v in rec.cols.items()})
    ch["sideslip"] = np.arctan2(ch["lateral_speed"], ch["speed"])
    return ch


def _measure(sw, chans, values, assignments, seed):
    chans = M.derive(chans, sw.channels) if chans else chans
    out, cache = {}, {}
    for name, m in sw.metrics.items():
        if m["kind"] == "channel":
            if "t" not in chans:
                raise M.MetricError(f"metric {name}: this run returned no channels (no 't')")
            out[name] = M.statistic(m, chans)
        elif m["kind"] == "value":
            if m["value"] not in values:
                raise M.MetricError(f"metric {name}: the run returned no value {m['value']!r} "
                                    f"(it returned: {', '.join(sorted(values)) or 'nothing'})")
            out[name] = M.number(values[m["value"]], name)
        else:
            out[name] = _procedure_metric(sw, name, m, assignments, seed, cache)
    series = None
    if sw.series is not None and chans:
        names = sw.series["channels"] or sorted(chans)
        missing = [n for n in names if n not in chans]
        if missing:
            raise M.MetricError(f"series: no channel {', '.join(missing)} (channels: {', '.join(sorted(chans))})")
        k = sw.series["every"]
        series = {n: np.asarray(chans[n], float)[::k].tolist() for n in (["t"] + [n for n in names if n != "t"])}
    return out, series


def _procedure_metric(sw, name, m, assignments, seed, cache):
    import json

    key = json.dumps([m["procedure"], m["params"]], sort_keys=True, default=str)
    if key not in cache:
        vpath = V.variant_vehicle(sw, assignments)
        res = call(procedure(m["procedure"]), vehicle=V.load_vehicle(vpath), params=m["params"], seed=seed,
                   as_kwargs=True)
        cache[key] = M.result_values(res)[0]
    vals = cache[key]
    if m["value"] not in vals:
        raise M.MetricError(f"metric {name}: {m['procedure']} returned no {m['value']!r} "
                            f"(it returned: {', '.join(sorted(vals))})")
    return M.number(vals[m["value"]], name)


# ----------------------------------------------------------------------- user callables

_modules: dict = {}


def resolve(ref):
    """The callable of ``module:function`` or ``/abs/file.py:function``."""
    mod, _, fn = ref.rpartition(":")
    if mod.endswith(".py"):
        m = _modules.get(mod)
        if m is None or m[0] != os.path.getmtime(mod):
            spec = importlib.util.spec_from_file_location(f"vsim_sweep_{abs(hash(mod))}", mod)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            m = _modules[mod] = (os.path.getmtime(mod), module)
        module = m[1]
    else:
        module = importlib.import_module(mod)
    try:
        return getattr(module, fn)
    except AttributeError:
        raise AttributeError(f"{ref}: {mod} has no {fn!r}") from None


def procedure(name):
    """A proving-ground procedure by name (``vehicle_sim.proving``), or a callable by
    reference (``module:function``, ``file.py:function``)."""
    if ":" in name:
        return resolve(name)
    try:
        import vehicle_sim.proving as proving
    except ImportError:
        raise LookupError(f"procedure {name!r}: vehicle_sim.proving is not available; "
                          f"give module:function or file.py:function") from None
    table = getattr(proving, "PROCEDURES", None)
    if isinstance(table, dict) and name in table:
        return table[name][0]              # (callable, description)
    fn = getattr(proving, name, None)
    if callable(fn):
        return fn
    known = sorted(table) if isinstance(table, dict) else []
    raise LookupError(f"procedure {name!r}: not in vehicle_sim.proving (procedures: {', '.join(known) or '?'})")


def call(fn, vehicle, params, seed, deadline=None, index=None, as_kwargs=False):
    """Call a procedure (``fn(vehicle, **params)``) or a user function
    (``fn(params=..., seed=..., vehicle=..., deadline=..., index=...)``, each keyword
    only if it accepts it)."""
    try:
        sig = inspect.signature(fn)
        accepts = set(sig.parameters)
        var_kw = any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values())
    except (TypeError, ValueError):
        accepts, var_kw = set(), True
    extra = {"seed": seed, "deadline": deadline, "index": index}
    if as_kwargs:
        kw = dict(params)
        kw.update({k: v for k, v in extra.items() if v is not None and (k in accepts) and k not in kw})
        return fn(vehicle, **kw)
    kw = {"params": params, "vehicle": vehicle, **extra}
    return fn(**{k: v for k, v in kw.items() if var_kw or k in accepts})
