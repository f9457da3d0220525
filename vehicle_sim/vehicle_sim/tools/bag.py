"""``vsim bag``: look into and repair recordings (rosbag2-format MCAP files).

    vsim bag info FILE.mcap [--json] [-v]            (python -m vehicle_sim.tools.bag info ...)
    vsim bag recover BROKEN.mcap -o FIXED.mcap
    vsim bag play FILE.mcap ...                      (= vsim play, vehicle_sim.ros.player)

The format is described in docs/recording.md and vehicle_sim.bag.writer.
"""

from __future__ import annotations

import argparse
import json
import sys

from ..bag.format import BagError
from ..bag.info import format_info, info
from ..bag.reader import BagReader
from ..bag.recover import recover
from ..sim import streams


def stream_info(path, fallback=None, topics=()):
    """Whether each recorded state stream holds every stamp the simulator published
    (vehicle_sim.sim.streams), for ``vsim bag info``: {"rates": {...} or None,
    "rates_from": "metadata" | "fallback", "streams": [{"name", "complete", "whole_run",
    "expected", "recorded", "missing", "summary"}]}. ``fallback``: the RunRates to use
    when the metadata has none; ``topics``: those the file should hold (a launcher knows
    its scenario's), a state stream among them absent from the file has no messages."""
    r = BagReader(path)
    rates = streams.run_rates(r)
    origin = "metadata"
    if rates is None and fallback is not None:
        rates, origin = fallback, "fallback"
    out = {"rates": None if rates is None else dict(vars(rates)), "rates_from": origin, "streams": []}
    if rates is None:
        return out
    for name in sorted(set(r.topics) | {t for t in topics if streams.stream_key(t)}):
        rep = streams.stream_report(r, name, rates) if name in r.topics else None
        if rep is None and name in r.topics:
            continue
        if rep is None or (not rep.recorded and not rep.unexpected):      # absent, or no message
            out["streams"].append({"name": name, "complete": False, "whole_run": False, "expected": None,
                                   "recorded": 0, "missing": None, "first_s": None, "last_s": None,
                                   "summary": f"{name}: no messages"})
            continue
        out["streams"].append({"name": name, "complete": rep.complete, "whole_run": rep.covers_run(rates),
                               "expected": rep.expected, "recorded": rep.recorded, "missing": len(rep.missing),
                               "first_s": rep.first_ns / 1e9, "last_s": rep.last_ns / 1e9, "summary": rep.describe()})
    return out


def format_streams(d):
    if d["rates"] is None:
        return "Streams:           not checked (no simulator rates in the metadata)"
    bad = [x for x in d["streams"] if not x["complete"]]
    lines = [f"Streams:           {'every' if not bad else 'NOT every'} message the simulator published "
             f"between each stream's first and last ({len(d['streams'])} state streams)"]
    for x in d["streams"]:
        lines.append(f"  {x['summary']}" + ("" if x["whole_run"] else " (not the whole run)"))
    return "\n".join(lines)


def build_parser():
    p = argparse.ArgumentParser(prog="vsim bag", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    pi = sub.add_parser("info", help="topics, types, counts, duration, rates of a recording")
    pi.add_argument("file")
    pi.add_argument("--json", action="store_true", help="print the information as JSON")
    pi.add_argument("-v", "--verbose", action="store_true", help="show metadata values in full")
    pr = sub.add_parser("recover", help="rebuild a valid file from a recording whose writer was killed")
    pr.add_argument("file")
    pr.add_argument("-o", "--output", required=True)
    sub.add_parser("play", help="republish a recording with /clock (vsim play --help)", add_help=False)
    return p


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["play"]:                  # a ROS participant: its own module and parser
        from ..ros.player import main as play_main

        return play_main(argv[1:], prog="vsim bag play")
    a = build_parser().parse_args(argv)
    try:
        if a.cmd == "info":
            d = info(a.file)
            if d["complete"]:
                d["streams"] = stream_info(a.file)
            print(json.dumps(d, indent=2) if a.json
                  else format_info(d, a.verbose) + ("\n" + format_streams(d["streams"]) if "streams" in d else ""))
            return 0
        if a.cmd == "recover":
            res = recover(a.file, a.output)
            print(f"recovered {res['messages']} messages from {res['chunks']} complete chunks into {a.output}"
                  + ("" if not res["problem"] else f" (input: {res['problem']})"))
            return 0
    except BrokenPipeError:                 # output piped into head & co.
        return 0
    except (BagError, OSError) as e:
        print(f"vsim bag {a.cmd}: {e}", file=sys.stderr)
        return 1
    return 2


if __name__ == "__main__":
    sys.exit(main())
