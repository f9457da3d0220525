"""``vsim test``: run a proving-ground procedure, write its report, print a summary.

    vsim test --list
    vsim test PROCEDURE VEHICLE [--out DIR] [--json] [--no-plots] [-p key=value ...]
              [--ros | --controller CMD] [--timeout S]

``--ros``: the car is the simulator node in lockstep, the procedure's own driver publishing
its commands through the ROS graph (same results as in process). ``--controller CMD``: a
user's controller node (the command line CMD, started in the same isolated ROS domain;
``external``: already running in the domain of ROS_DOMAIN_ID) drives the procedures whose
driver follows a path at a speed (iso4138, iso3888_2), given each period's task on
/proving/task (vehicle_sim.ros.proving_backend, README.md, "Proving ground").

Parameters are the procedure's keyword arguments; values are read as YAML scalars or
lists (``-p radius=80``, ``-p ay_levels=[1,2,3]``, ``-p method=constant_speed``).
Progress goes to stderr, the summary (or, with --json, the metrics JSON) to stdout.
"""
from __future__ import annotations

import inspect
import json
import sys
import time

import yaml

from . import report


def parse_params(items, fn):
    sig = inspect.signature(fn)
    allowed = [n for n, p in sig.parameters.items() if p.kind == p.KEYWORD_ONLY
               and n not in ("backend", "progress")]
    out = {}
    for it in items or ():
        key, sep, val = it.partition("=")
        if not sep:
            raise ValueError(f"-p {it!r}: expected key=value")
        if key not in allowed:
            raise ValueError(f"-p {key}: not a parameter of this procedure (parameters: {', '.join(allowed)})")
        v = yaml.safe_load(val)
        _check_type(key, val, v, sig.parameters[key].default)
        out[key] = tuple(v) if isinstance(v, list) else v
    return out


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_type(key, text, value, default):
    """A ValueError naming the parameter and the value when ``value`` is not of the kind
    of the parameter's default (a number, a flag, a text, a list of numbers); a default
    of None takes anything."""
    if default is None or default is inspect.Parameter.empty:
        return
    if isinstance(default, bool):
        ok, kind = isinstance(value, bool), "true or false"
    elif _is_number(default):
        ok, kind = _is_number(value), "a number"
    elif isinstance(default, str):
        ok, kind = isinstance(value, str), "a text"
    elif isinstance(default, (tuple, list)):
        numbers = all(_is_number(x) for x in default)
        ok = isinstance(value, list) and (not numbers or all(_is_number(x) for x in value))
        kind = "a list of numbers, e.g. [1, 2]" if numbers else "a list"
    else:
        return
    if not ok:
        raise ValueError(f"-p {key}={text}: {kind} is needed (default {default!r})")


class Bar:
    """A one-line progress indication on stderr."""

    def __init__(self, stream=sys.stderr):
        self.stream, self.t0 = stream, time.monotonic()

    def __call__(self, fraction, text):
        n = int(round(20 * fraction))
        self.stream.write(f"\r[{'#' * n}{'.' * (20 - n)}] {100 * fraction:3.0f}% "
                          f"{time.monotonic() - self.t0:5.1f} s  {text[:70]:<70}")
        self.stream.flush()

    def done(self):
        self.stream.write("\n")


def main(args):
    from . import PROCEDURES
    if args.list or not args.procedure:
        from .backend import TASK_PROCEDURES
        for name, (fn, desc) in PROCEDURES.items():
            print(f"  {name:<12} {desc}{'  [--controller]' if name in TASK_PROCEDURES else ''}")
        print("  (every procedure but kc also runs with --ros; [--controller]: a user's controller can drive it)")
        return 0 if args.list else 2
    if args.procedure not in PROCEDURES:
        print(f"vsim test: unknown procedure {args.procedure!r} (vsim test --list)", file=sys.stderr)
        return 2
    if not args.vehicle:
        print("vsim test: VEHICLE is required (a shipped vehicle name or a file)", file=sys.stderr)
        return 2
    fn = PROCEDURES[args.procedure][0]
    try:
        params = parse_params(args.param, fn)
    except ValueError as e:
        print(f"vsim test: {e}", file=sys.stderr)
        return 2
    bar = Bar()
    try:
        backend, note = _backend(args)
    except (ValueError, FileNotFoundError, RuntimeError) as e:
        print(f"vsim test: {e}", file=sys.stderr)
        return 2
    try:
        kw = {} if backend is None else {"backend": lambda vehicle: backend}
        vehicle = args.vehicle if backend is None else backend.vehicle
        result = fn(vehicle, progress=None if args.quiet else bar, **params, **kw)
    except (ValueError, FileNotFoundError) as e:
        given = f" (with {', '.join(args.param)})" if args.param else ""
        print(f"\nvsim test {args.procedure}: {e}{given}", file=sys.stderr)
        return 2
    except RuntimeError as e:              # the ROS graph did not answer (ProvingGraphError)
        print(f"\nvsim test: {e}", file=sys.stderr)
        return 1
    finally:
        if backend is not None:
            backend.close()
    if note:
        result.notes.append(note)
    if not args.quiet:
        bar(1.0, "done")
        bar.done()
    paths = report.write(result, args.out, figures=not args.no_plots)
    if args.json:
        print(json.dumps(result.as_json(), indent=1))
    else:
        print(report.summary(result))
        print(f"report {paths['report']}\njson   {paths['json']}\ncsv    {paths['csv']}")
    return 0


def _backend(args):
    """(backend or None for in process, a note for the report) from --ros / --controller;
    the ROS backend comes from ``args.make_backend`` (set by ``vsim``'s parser: this
    package stays ROS-free)."""
    from .backend import TASK_PROCEDURES
    if not (args.ros or args.controller):
        return None, ""
    if args.procedure == "kc":
        raise ValueError("kc: the K&C rig drives no car (a kinematic solve): --ros and --controller do not apply")
    if args.controller and args.procedure not in TASK_PROCEDURES:
        raise ValueError(f"{args.procedure}: its input is prescribed (a steer or pedal program): a controller "
                         f"cannot drive it; --controller works with {', '.join(TASK_PROCEDURES)} (use --ros "
                         "for this one)")
    make = getattr(args, "make_backend", None)
    if make is None:
        raise ValueError("--ros / --controller: no ROS backend here (run through the vsim command)")
    bk = make(args.vehicle, controller=args.controller, timeout=args.timeout)
    if args.controller:
        return bk, (f"Driven through the ROS graph (simulator node in lockstep, ROS domain {bk.env.domain_id}) by a "
                    f"user's controller: `{args.controller}`; it was given each period's task on /proving/task.")
    return bk, (f"Run through the ROS graph: simulator node in lockstep (ROS domain {bk.env.domain_id}), the "
                "procedure's own driver publishing its commands.")


def add_arguments(p):
    p.add_argument("procedure", nargs="?", help="procedure name (see --list)")
    p.add_argument("vehicle", nargs="?", help="shipped vehicle name or vehicle file")
    p.add_argument("--list", action="store_true", help="list the procedures")
    p.add_argument("--out", default="out/proving", help="output directory (default out/proving)")
    p.add_argument("--json", action="store_true", help="print the metrics JSON instead of the summary")
    p.add_argument("--no-plots", action="store_true", help="do not draw the PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress indication")
    p.add_argument("-p", "--param", action="append", metavar="KEY=VALUE", help="procedure parameter (repeatable)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--ros", action="store_true",
                   help="run the car as the simulator node in lockstep, the procedure's driver publishing through ROS")
    g.add_argument("--controller", metavar="CMD",
                   help="a user's controller node drives (iso4138, iso3888_2): the command line that starts it, "
                        "or 'external' for one already running in ROS_DOMAIN_ID")
    p.add_argument("--timeout", type=float, default=60.0,
                   help="with --ros/--controller: wall s without an answer from the graph before failing (default 60)")
