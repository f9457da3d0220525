"""The dependency direction of the code (docs/architecture.md), checked on every import
statement of every module, those inside functions included.

* ``vehicle_sim.core`` (the physics) imports nothing else of the project and nothing of
  ROS: it is plain numpy/numba code that any script can use.
* Only ``vehicle_sim.ros`` (and the ``driver_nodes`` ROS package) imports rclpy.
* ``vehicle_sim.drivers`` (the ROS-free controllers) imports nothing else of the project.
* Each sub-package imports only the layers below it (the table ``ALLOWED``); nothing in
  ``vehicle_sim`` imports ``driver_nodes`` (the dependency runs one way).
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "vehicle_sim" / "vehicle_sim"

#: sub-package -> the project sub-packages it may import (besides itself)
ALLOWED = {
    "core": set(),
    "drivers": set(),
    "config": {"core", "drivers"},
    "sim": {"core", "config", "drivers"},
    "proving": {"core", "config", "drivers", "sim"},
    "bag": {"core", "config", "drivers"},
    "ros": {"core", "config", "drivers", "sim", "bag", "testing", "proving"},
    "testing": {"core", "config", "drivers", "sim", "bag", "ros"},
    "tools": {"core", "config", "drivers", "sim", "bag", "ros", "testing", "proving", "sweep"},
    # parameter sweeps: ROS-free; runs in the ROS graph go through ros.sweep_graph (no rclpy)
    "sweep": {"core", "config", "drivers", "sim", "bag", "ros", "testing", "proving"},
}
#: thin modules kept at the names users type (vehicle_sim.sim_node, ...): they re-export
#: a module of a sub-package and may import any of them
ENTRY_POINT_MODULES = {"sim_node", "recorder", "cli", "simulator"}
#: ROS packages a module may import only where ROS messages belong
ROS_MESSAGE_PREFIXES = ("rclpy", "rosidl", "rcl_interfaces", "builtin_interfaces", "std_srvs", "rosgraph_msgs",
                        "std_msgs", "geometry_msgs", "nav_msgs", "sensor_msgs", "diagnostic_msgs", "tf2_msgs",
                        "vehicle_sim_msgs", "ackermann_msgs", "visualization_msgs")
ROS_FREE = {"core", "drivers", "config", "sim", "proving", "sweep"}


def _modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG)
        parts = rel.with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield path, ("vehicle_sim",) + parts


def _imports(path, modname):
    """(line, absolute module name) of every import in the file."""
    tree = ast.parse(path.read_text(), str(path))
    is_pkg = path.name == "__init__.py"
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = list(modname if is_pkg else modname[:-1])
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            subs = [f"{target}.{a.name}" for a in node.names if target.split(".")[0] == "vehicle_sim" and (
                (PKG.joinpath(*target.split(".")[1:], a.name)).is_dir()
                or PKG.joinpath(*target.split(".")[1:], f"{a.name}.py").is_file())]
            out += [(node.lineno, t) for t in subs] if subs else [(node.lineno, target)]
    return out


def _violations():
    bad = []
    for path, mod in _modules():
        where = str(path.relative_to(ROOT))
        sub = mod[1] if len(mod) > 1 else None
        for line, target in _imports(path, mod):
            top = target.split(".")[0]
            if top == "driver_nodes":
                bad.append(f"{where}:{line}: imports {target} (vehicle_sim must not depend on driver_nodes)")
            if top == "rclpy" and sub != "ros":
                bad.append(f"{where}:{line}: imports {target} (only vehicle_sim.ros imports rclpy)")
            if sub in ROS_FREE and top.startswith(ROS_MESSAGE_PREFIXES):
                bad.append(f"{where}:{line}: imports {target} (vehicle_sim.{sub} is ROS-free)")
            if top != "vehicle_sim" or sub in ENTRY_POINT_MODULES or sub is None:
                continue
            parts = target.split(".")
            if len(parts) < 2:
                bad.append(f"{where}:{line}: imports the package root {target}")
                continue
            other = parts[1]
            if other != sub and other not in ALLOWED.get(sub, set()):
                bad.append(f"{where}:{line}: vehicle_sim.{sub} imports {target} "
                           f"(allowed: {', '.join(sorted(ALLOWED.get(sub, ()))) or 'nothing else of the project'})")
    return bad


def test_every_module_belongs_to_a_sub_package_with_a_place_in_the_layers():
    for path, mod in _modules():
        if len(mod) == 1:
            continue
        assert mod[1] in ALLOWED or mod[1] in ENTRY_POINT_MODULES or path.parent == PKG and mod[1] in (
            "vehicles", "tires"), f"{path.relative_to(ROOT)}: not in a sub-package of the layer table"


def test_imports_follow_the_dependency_direction():
    bad = _violations()
    assert not bad, "imports against the layering (docs/architecture.md):\n  " + "\n  ".join(bad)


@pytest.mark.parametrize("sub", sorted(ALLOWED))
def test_the_checker_sees_the_imports_of(sub):
    """The check is not vacuous: every sub-package has modules with imports it parses."""
    mods = [(p, m) for p, m in _modules() if len(m) > 1 and m[1] == sub]
    assert mods and any(_imports(p, m) for p, m in mods)


def test_the_checker_catches_a_forbidden_import(tmp_path, monkeypatch):
    fake = tmp_path / "vehicle_sim"
    (fake / "core").mkdir(parents=True)
    (fake / "core" / "__init__.py").write_text("")
    (fake / "core" / "bad.py").write_text("def f():\n    from ..sim import simulator\n    import rclpy\n")
    monkeypatch.setattr(__import__(__name__), "PKG", fake)
    monkeypatch.setattr(__import__(__name__), "ROOT", tmp_path)
    bad = _violations()
    assert any("vehicle_sim.core imports vehicle_sim.sim" in b for b in bad)
    assert any("only vehicle_sim.ros imports rclpy" in b for b in bad)


MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 150


def test_no_module_over_600_lines_and_no_function_over_150():
    """Rooms of a size one can read (#16): every module of vehicle_sim and driver_nodes."""
    big = []
    for path in sorted(PKG.rglob("*.py")) + sorted((ROOT / "driver_nodes").rglob("*.py")):
        text = path.read_text()
        n = text.count("\n")
        where = path.relative_to(ROOT)
        if n > MAX_MODULE_LINES:
            big.append(f"{where}: {n} lines")
        for node in ast.walk(ast.parse(text, str(path))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > MAX_FUNCTION_LINES:
                    big.append(f"{where}:{node.lineno}: {node.name}() has {length} lines")
    assert not big, "too big to read in one go:\n  " + "\n  ".join(big)


def test_a_driver_reads_its_scenario_and_drives_without_numba_or_scipy():
    """What the driver node does (driver_nodes/driver_node.py: the scenario loaded without
    the power balance, its driver built and run) imports neither numba nor scipy: they
    took 3.5 of its 4 s of start-up, in every ROS test and launch with a driver."""
    import subprocess
    import sys

    code = ("import sys\n"
            "from vehicle_sim.config import scenario as S\n"
            "from vehicle_sim.config.driver import make_driver\n"
            "from vehicle_sim.drivers import observation\n"
            "sc = S.load('paper_turn_double_wishbone', solve_power_balance=False)\n"
            "d = make_driver(sc.driver, (sc.initial.x, sc.initial.y, sc.initial.yaw))\n"
            "d.reset()\n"
            "d.update(observation(0.0, (0.0, 0.0, 0.5), (0.0, 0.0, 0.0, 1.0), (20.0, 0.0, 0.0), (0.0, 0.0, 0.0)))\n"
            "print(sorted(m for m in ('numba', 'scipy', 'llvmlite') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", out.stdout
