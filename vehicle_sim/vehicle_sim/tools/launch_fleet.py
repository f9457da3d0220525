"""``vsim launch`` of a scenario with several vehicles (``vehicle_sim.config.fleet``): the
fleet node (``vehicle_sim.ros.fleet_node``, every vehicle in one process on one clock)
and one driver node per vehicle that has a driver, each in its vehicle's namespace;
once every driver is connected the fleet is resumed (``/sim/resume``).

The drivers read their vehicle as a single-vehicle scenario written to a temporary
directory (``fleet.write_member_scenarios``). Recording and the live view are per
vehicle: run ``vsim record`` / ``vsim view --namespace /car1`` beside it.
"""

from __future__ import annotations

import sys
import tempfile


def fleet_argv(sc_path, args):
    argv = [sys.executable, "-m", "vehicle_sim.ros.fleet_node", "--ros-args", "-p", f"scenario:={sc_path}",
            "-p", "start_paused:=true", "-p", "on_model_error:=exit"]
    if args.mode:
        argv += ["-p", f"mode:={args.mode}"]
    if args.duration is not None:
        argv += ["-p", f"duration:={float(args.duration)}"]
    return argv


def cmd_launch_fleet(args):
    from ..config import fleet as F
    from ..config import scenario as S
    from .launcher import Launcher, _driver_argv, slow_start_notice

    try:
        fl = F.load(args.scenario)
    except S.ScenarioError as e:
        print(f"vsim: {e}", file=sys.stderr)
        return 2
    if getattr(args, "output", None) and not args.no_record:
        print(f"vsim launch: --output {args.output}: {fl.name} has {len(fl.members)} vehicles, and recording is "
              f"per vehicle: run vsim record beside the fleet (its topics under {fl.members[0].namespace}, ...)",
              file=sys.stderr)
        return 2
    if getattr(args, "compose", False):
        print(f"vsim launch: --compose is not supported for a fleet ({fl.name}): its drivers run as processes "
              f"of their own", file=sys.stderr)
        return 2
    L = Launcher(args)
    L.setup_domain()
    L.install_signals()
    mode = args.mode or fl.first.mode
    L.say(f"scenario {fl.name} ({fl.path}): {len(fl.members)} vehicles, mode {mode}, "
          f"ROS_DOMAIN_ID={L.env.get('ROS_DOMAIN_ID', '0')}")
    if getattr(args, "view", False) or (fl.raw.get("record") and not args.no_record):
        L.say("--view and recording are per vehicle with several vehicles: run vsim view --namespace "
              f"{fl.members[0].namespace} (or vsim record) beside the fleet")
    tmp = tempfile.TemporaryDirectory(prefix="vsim-fleet-")
    ros = None
    try:
        files = F.write_member_scenarios(fl, tmp.name)
        extra = ["-p", "wait_for_command:=true"] if mode != "lockstep" else []
        sim = L.start("sim", fleet_argv(fl.path, args) + extra)
        needs = []
        for m in fl.members:
            if m.scenario.has_driver and not args.no_driver:
                L.start(f"driver_{m.name}", _driver_argv(files[m.name], m.namespace, args))
                needs += [(f"{m.namespace}/odom", "driver", "sub"), (f"{m.namespace}/command", "driver", "pub")]
        for w in args.wait_for or []:
            topic, _, who = w.partition("@")
            needs.append((topic, who, "sub"))
        from ..ros.graph import LaunchGraph

        ros = LaunchGraph()
        alive = lambda: L._signal is None and all(n.poll() is None for n in L.nodes)  # noqa: E731
        ok = ros.wait(lambda: all(ros.has_endpoint(t, who, kind) for t, who, kind in needs), args.connect_timeout,
                      alive)
        if not ok or ros.trigger("/sim/resume", getattr(args, "start_timeout", 600.0), alive,
                                  on_slow=slow_start_notice(L)) is None:
            if alive():
                L.say("the nodes did not connect (or /sim/resume failed)")
                L.stop_all()
                return 1
        else:
            L.say("all nodes connected: simulation running")
        return L.supervise(sim, ros, args.duration if args.duration is not None else fl.first.duration)
    finally:
        L.close()
        tmp.cleanup()
