"""``vsim check FILE...``: validate scenario, vehicle, tyre and height-grid files fully,
with the code the simulator node and the Python API load them with.

* a **scenario** (YAML with ``vehicle``): the scenario's fields, then its vehicle file
  (schema, units, ranges, the linkage geometry of config/linkage.py), its road (and
  height grid), its driver's parameters, and the initial state the simulator would
  start from (static equilibrium: it must be finite);
* a **vehicle** (YAML with ``chassis`` or ``extends``): the same vehicle checks and the
  initial state at rest on a level road;
* a **tyre** file (``.tir``): read and packed as a vehicle's ``tir_file`` is;
* a **height grid** (``.npz``, ``.csv``): read and packed as a road's ``file`` is.

Each failure is one line ``FAIL <file>: field '<path>' = <value>: <why>`` (no
traceback); the exit status is 2 when any file failed, else 0.
"""

from __future__ import annotations

import os

from ..config import scenario as S
from ..config.files import read_yaml
from ..config.schema import ConfigError

#: what a check raises for a bad file (besides OSError; anything else is a bug and propagates)
ERRORS = (ConfigError, ValueError)


def kind_of(path):
    """'tire', 'grid', 'vehicle' or 'scenario' (by suffix, then by the YAML's fields)."""
    p = os.fspath(path).lower()
    if p.endswith(".tir"):
        return "tire"
    if p.endswith((".npz", ".csv")):
        return "grid"
    if os.path.isfile(path) and p.endswith((".yaml", ".yml")):
        try:
            d = read_yaml(path, "file", ConfigError)
        except ConfigError:
            return "scenario"            # the scenario loader reports what is wrong with it
        if isinstance(d, dict) and "vehicle" not in d and ({"chassis", "extends", "front", "rear"} & set(d)):
            return "vehicle"
    return "scenario"


def _initial_state(vehicle, terrain=None, initial=None):
    """The simulator at its initial state (raises ModelError when it is not finite)."""
    from ..sim.simulator import Simulator

    sim = Simulator(vehicle, terrain=terrain)
    if initial is not None:
        sim.reset(initial.x, initial.y, initial.yaw, initial.speed, initial.gear)
    return sim


def check_file(path):
    """Validate one file; returns the lines to print after ``ok``. Raises ConfigError
    (or the ModelError of an initial state that is not finite) for a bad file."""
    from ..config import vehicle as C
    from ..core.model import ModelError

    kind = kind_of(path)
    if kind == "tire":
        from ..core.tires import magic_formula as mf

        params = mf.read_tir(path)              # its errors name the file and the line
        try:
            p = mf.pack(params)
        except ValueError as e:                 # a value out of its range: name the file too
            raise ConfigError(f"{path}: {e}") from None
        return [f"{path}: tyre parameter file, {len(p)} MF parameters"]
    if kind == "grid":
        from ..config import road

        t = road.load_grid(path)
        return [f"{path}: height grid, {len(t)} packed values"]
    if kind == "vehicle":
        v = C.load_vehicle(path)
        try:
            _initial_state(v)
        except ModelError as e:
            raise ConfigError(f"{path}: the vehicle does not settle to a finite state at rest: {e}") from None
        return [f"{path}: vehicle {v.name}, {v.total_mass:.1f} kg, wheelbase {v.wheelbase:.3f} m, "
                f"steering-wheel lock +-{v.steering_wheel_lock:.3f} rad"]
    from ..config import fleet

    if fleet.is_fleet(path):
        fl = fleet.load(path)
        return [f"{fl.path}: {fl.name}, {len(fl.members)} vehicles"] + [
            f"{m.name}: {os.path.basename(m.scenario.vehicle)}, namespace {m.namespace}, command "
            f"{m.command_interface}, driver {m.scenario.driver.get('type') if m.scenario.driver else 'external'}"
            for m in fl.members]
    sc = S.load(path)
    try:
        v = C.load_vehicle(sc.vehicle)
    except ConfigError as e:
        raise S.ScenarioError(f"{sc.path}: field 'vehicle' = {sc.raw['vehicle']!r}: invalid vehicle: {e}") from None
    terrain = sc.terrain()
    try:
        _initial_state(v, terrain, sc.initial)
    except ModelError as e:
        raise S.ScenarioError(f"{sc.path}: the initial state is not finite: {e}") from None
    drv = sc.driver.get("type") if sc.driver else "external"
    lines = [f"{sc.path}: {sc.name}, vehicle {os.path.basename(sc.vehicle)} ({v.name}, {v.total_mass:.1f} kg), "
             f"driver {drv}, mode {sc.mode}, duration {sc.duration} s"]
    b = sc.initial.speed_from
    if b is not None:
        lines.append(f"initial speed {b['speed']:.3f} m/s from the power balance in gear {b['gear']} at "
                     f"throttle {b['throttle']:g}: engine {b['engine_speed']:.1f} rad/s, slip "
                     f"{100 * b['slip']:.2f} %, {b['power'] / 1e3:.1f} kW at the wheels"
                     f"{', in the rev limiter band' if b['rev_limited'] else ''}")
    return lines


def cmd_check(args):
    status = 0
    for f in args.files:
        try:
            lines = check_file(f)
        except OSError as e:
            print(f"FAIL {f}: {e.strerror or e}")
            status = 2
            continue
        except ERRORS as e:
            print(f"FAIL {e}")
            status = 2
            continue
        print(f"ok   {lines[0]}")
        for line in lines[1:]:
            print(f"     {line}")
    return status
