"""``vsim``: launch scenarios (simulator, driver, recorder) and run the simulator alone.

    vsim launch SCENARIO [--mode lockstep|realtime|fast] [--duration S] [--isolated] ...
    vsim sim [SCENARIO] [--vehicle V] [--mode M] [-p name:=value ...]   # for an external controller
    vsim driver SCENARIO                                                 # the scenario's driver alone
    vsim check FILE...                                                   # validate scenario/vehicle/tyre/grid files
    vsim list                                                            # shipped scenarios and vehicles
    vsim test --list | vsim test PROCEDURE VEHICLE [--out DIR] [--json] [-p key=value ...]   # proving ground
                                          [--ros | --controller CMD]   # ... through the ROS graph
    vsim record | bag | play | replay | resim ...                        # recording tools (docs/recording.md)
    vsim sweep SWEEP.yaml [--workers N] | plot DIR                       # parameter sweeps (docs/sweeps.md)
    vsim view [--namespace NS] [--connect URL]                           # live Rerun view (docs/connect.md)
    python -m vehicle_sim.cli ...                                        # the same without the script

The launcher (launch, sim, driver) is vehicle_sim.tools.launcher.
"""

from __future__ import annotations

import argparse
import difflib
import math
import os
import sys

from ..config import scenario as S
from .check import cmd_check
from .launcher import cmd_driver, cmd_launch, cmd_sim, recorder_available


def cmd_list(args):
    print("scenarios (" + S.SCENARIO_DIR + "):")
    for n in S.shipped_scenarios():
        print(f"  {n}")
    print("vehicles (" + S.VEHICLE_DIR + "):")
    for f in sorted(os.listdir(S.VEHICLE_DIR)):
        if f.endswith(".yaml"):
            print(f"  {f[:-5]}")
    print(f"recorder: {'installed' if recorder_available() else 'not installed'}")
    return 0


def _proving_ros_backend(vehicle, **kw):
    """``vsim test --ros / --controller``: the proving ground's ROS lockstep backend."""
    from ..ros.proving_backend import RosLockstep

    return RosLockstep(vehicle, **kw)


def build_parser():
    ap = argparse.ArgumentParser(prog="vsim", description="vehicle_sim launcher",
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)

    def common(p):
        p.add_argument("--mode", choices=S.MODES, help="override the scenario's mode")
        p.add_argument("--duration", type=float, help="override the duration (s of simulation time)")
        p.add_argument("--namespace", help="override the scenario's namespace")
        p.add_argument("-p", "--param", action="append", metavar="NAME:=VALUE",
                       help="simulator parameter (repeatable), e.g. -p publish_rate:=200")
        p.add_argument("--params-file", help="ROS parameter YAML file for the simulator")
        p.set_defaults(ros_params=True)         # -p / --driver-param are ROS overrides (checked in main)
        p.add_argument("--isolated", action="store_true",
                       help="own free ROS domain, localhost discovery, UDPv4 (for scripts and CI)")
        p.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID for all nodes")
        p.add_argument("--log-dir", help="also write each node's output to DIR/NAME.log")
        p.add_argument("--quiet", action="store_true", help="do not copy the nodes' output")
        p.add_argument("--stop-timeout", type=float, default=10.0,
                       help="s to wait after SIGINT before SIGKILL (default 10)")

    p = sub.add_parser("launch", help="simulator + driver (+ recorder) for a scenario")
    p.add_argument("scenario", help="scenario file or shipped scenario name")
    common(p)
    p.add_argument("--no-driver", action="store_true", help="do not start the driver (external controller)")
    p.add_argument("--no-record", action="store_true", help="do not start the recorder")
    p.add_argument("--output", help="recording output path (default: the scenario's record.output)")
    p.add_argument("--driver-param", action="append", metavar="NAME:=VALUE", help="driver parameter")
    p.add_argument("--compose", action="store_true",
                   help="run the driver in the simulator's process (ROS composition: the same nodes, "
                        "topics and messages, in-process delivery; lockstep runs about 1.25x as fast)")
    p.add_argument("--connect-timeout", type=float, default=60.0,
                   help="s to wait for the nodes to connect (default 60)")
    p.add_argument("--start-timeout", type=float, default=600.0,
                   help="s to wait for the simulator's services while it is running (its first run on a "
                        "machine compiles the core, a minute or two on a busy one; default 600)")
    p.add_argument("--recorder-timeout", type=float, default=15.0,
                   help="s to wait for the recorder's subscriptions before starting anyway (default 15)")
    p.add_argument("--progress", type=float, default=10.0, metavar="S",
                   help="print the simulation time every S s of wall time (0: never; default 10)")
    p.add_argument("--on-driver-exit", choices=("stop", "safe"), default="stop",
                   help="when the driver dies: stop every node (default, exit 1), or keep simulating "
                        "and recording on the watchdog's safe command until the duration")
    p.add_argument("--strict-recording", action="store_true",
                   help="exit 4 when the run ended normally but its recording lacks messages the simulator "
                        "published (without it: a warning, exit 0)")
    p.add_argument("--view", action="store_true",
                   help="live view in Rerun (vsim view): starts a viewer bound to 127.0.0.1 (see --view-port)")
    p.add_argument("--view-port", type=int, default=9876, help="port of the viewer --view starts (default 9876)")
    p.add_argument("--view-save", metavar="FILE.rrd", help="the viewer writes the live stream here instead of "
                                                          "opening a window (scripts, CI)")
    p.add_argument("--view-rate", type=float, default=10.0, help="live view updates per wall s (default 10)")
    p.add_argument("--view-connect", metavar="URL", help="stream to this running viewer instead of starting one")
    p.add_argument("--wait-for", action="append", metavar="TOPIC[@NODE]",
                   help="do not start the simulation before TOPIC has a subscription (from a node whose "
                        "name contains NODE); repeatable. E.g. --wait-for odom@my_controller")
    p.set_defaults(func=cmd_launch)

    p = sub.add_parser("sim", help="the simulator alone (for an external controller)")
    p.add_argument("scenario", nargs="?", help="scenario file or shipped name (optional)")
    common(p)
    p.add_argument("--vehicle", help="vehicle file or shipped vehicle name")
    p.add_argument("--paused", action="store_true", help="start paused (call <ns>/sim/resume)")
    p.add_argument("--component", action="append", metavar="MODULE:CALLABLE",
                   help="run this controller node in the simulator's process, on its executor (repeatable; "
                        "MODULE may be a .py file; see vehicle_sim/ros/container.py)")
    p.set_defaults(func=cmd_sim)

    p = sub.add_parser("driver", help="the scenario's driver alone")
    p.add_argument("scenario")
    common(p)
    p.add_argument("--driver-param", action="append", metavar="NAME:=VALUE")
    p.set_defaults(func=cmd_driver)

    p = sub.add_parser("check", help="validate scenario, vehicle, tyre (.tir) and height-grid files fully")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("list", help="shipped scenarios and vehicles")
    p.set_defaults(func=cmd_list)

    p = sub.add_parser("test", help="proving-ground procedure on a vehicle (vsim test --list)")
    from ..proving import command as proving_command
    proving_command.add_arguments(p)
    p.set_defaults(func=proving_command.main, make_backend=_proving_ros_backend)
    for name, (mod, _) in PASSTHROUGH.items():      # listed in --help; handled in main()
        sub.add_parser(name, help=f"see {mod} (vsim {name} --help)", add_help=False)
    return ap


# Sub-commands implemented by other modules: vsim NAME ARGS -> module.main(prefix + ARGS)
PASSTHROUGH = {
    "record": ("vehicle_sim.ros.recorder", []),
    "bag": ("vehicle_sim.tools.bag", []),
    "play": ("vehicle_sim.ros.player", []),
    "replay": ("vehicle_sim.tools.replay", []),
    "resim": ("vehicle_sim.tools.resim", []),
    "sweep": ("vehicle_sim.sweep.cli", []),
    "view": ("vehicle_sim.tools.view", []),
}


def main(argv=None):
    argv_given = argv
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in PASSTHROUGH:
        import importlib

        mod, prefix = PASSTHROUGH[argv[0]]
        try:
            m = importlib.import_module(mod)
        except ImportError as e:
            print(f"vsim {argv[0]}: {mod} is not available ({e})", file=sys.stderr)
            return 2
        return m.main(prefix + argv[1:])
    args = build_parser().parse_args(argv)
    bad = _check_launch_args(args) if getattr(args, "ros_params", False) else None
    if bad:
        print(f"vsim {args.command}: {bad}", file=sys.stderr)
        return 2
    code = args.func(args)
    if "vehicle_sim.ros.graph" in sys.modules:      # a launching command's graph participant
        from ..ros.graph import close_all

        close_all(code if argv_given is None else None)   # bounded exit only for the command line
    return code


def _check_launch_args(args):
    """What is wrong with the simulator's overrides of a launching command (before any
    node starts), or None: --duration, the NAME:=VALUE form of -p and --driver-param, and
    -p names the simulator declares (a fleet's node declares others)."""
    d = args.duration
    if d is not None and not (math.isfinite(d) and d >= 0.0):
        return f"--duration {d:g}: must be >= 0 (s of simulation time; 0 = until stopped)"
    for opt, items in (("-p", args.param), ("--driver-param", getattr(args, "driver_param", None))):
        for it in items or ():
            name, sep, _ = it.partition(":=")
            if not sep or not name:
                return f"{opt} {it!r}: expected NAME:=VALUE (ROS's form, e.g. publish_rate:=200)"
    if args.param and not _fleet(args):
        from ..ros.sim_params import declared_names

        known = declared_names()
        for it in args.param:
            name = it.partition(":=")[0]
            if name not in known:
                close = difflib.get_close_matches(name, known, 1)
                return (f"-p {it!r}: the simulator has no parameter {name!r}"
                        + (f" (did you mean {close[0]!r}?)" if close else "")
                        + "; python -m vehicle_sim.sim_node --help lists them")
    return None


def _fleet(args):
    """Whether the command's scenario is a fleet's (its node declares other parameters);
    False when there is none or it cannot be read (the command reports that itself)."""
    from ..config import fleet

    try:
        return bool(getattr(args, "scenario", None)) and fleet.is_fleet(args.scenario)
    except S.ScenarioError:             # an unreadable scenario is the command's to report
        return False


if __name__ == "__main__":
    sys.exit(main())
