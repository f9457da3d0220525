"""Benchmark of the ROS layer: real-time keeping and lockstep throughput.

    python -m vehicle_sim.tools.bench_nodes                        # the default run (about 2 min)
    python -m vehicle_sim.tools.bench_nodes --realtime-seconds 60  # the full 60 s realtime cases
    python -m vehicle_sim.tools.bench_nodes --cases lockstep --lockstep-repeat 5

Cases (each in its own isolated ROS domain, the simulator in its own process; this
process observes with rclpy's EventsExecutor, a fraction of the cost per message of
SingleThreadedExecutor, so that the observer is not the bottleneck):

* ``realtime100`` / ``realtime500``: realtime mode, 1 kHz physics, 100 (500) Hz
  publishing for ``--realtime-seconds`` s; this process subscribes to every state topic
  (as a recorder would). The simulator reports its realised real-time factor and its
  late ticks (steps executed more than one physics period after their deadline). Right
  around each, a bare 1 kHz ``time.sleep`` loop with absolute deadlines runs in this
  process for ``--baseline-seconds`` in all (default: as long as the case), half right
  before and half right after it: its fraction of wake-ups more than 1 ms late is the
  machine's own scheduling noise over the same stretch of time; ``late_ratio_*`` = the
  simulator's late-tick fraction over it (a bare loop without a late wake-up counts as
  one, so the ratio stays finite). Both counts come from rare stalls of the machine (a
  wake-up a few ms late makes a few late deadlines at once), so a baseline shorter than
  the case weighs a handful of events against another handful: with equal lengths,
  bracketing the case, the ratio compares like with like. The same comparison by stalls
  (``stall_ratio_*``: the simulator's ``late_episodes``, runs of late ticks after an
  on-time one, per tick, over the bare loop's runs of late wake-ups per wake-up) counts
  independent events, so it comes with an exact 95 % interval
  (``stall_ratio_*_interval``, :func:`rate_ratio`): a late ratio of 1.7 from 29 late ticks
  against 17 is a handful of stalls against another handful, and the interval says so.
* ``lockstep``: lockstep mode with the driver node (the paper's turn,
  scenarios/paper_turn_double_wishbone.yaml) as an external controller in a third
  process at 100 Hz, odometry also collected here; alternating with the same closed loop
  in this process without ROS (the same car, driver and manoeuvre: ``Session.run``),
  whose time inside ``Simulator.step`` gives the physics-only real-time factor.
  ``lockstep_fraction_of_physics`` = the best lockstep real-time factor over the best
  physics-only one (the best of ``--lockstep-repeat`` runs each, as ``tools/bench.py``
  keeps the best run: the least disturbed). The simulator's own split of a control
  period (physics, publishing, waiting for the command) is reported beside it. Each
  round also runs the driver composed into the simulator's process (``vsim launch
  --compose``, vehicle_sim.ros.container): ``lockstep_composed_*``, the same figures,
  and ``*_physics_share_in_node``, the physics' share of the node's control period
  within each run (free of the machine's drift between runs).

Targets (issue #14): real-time factors 1.000 +- 0.002, late ratios <= 1.5, lockstep
fraction of physics >= 0.6. ``make bench`` merges :func:`figures` into its JSON line;
run alone, the last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

from .. import testing
from ..sim.topics import STATE_KEYS, TOPICS, topic_name

NS = "/vehicle"
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__)))))
SCENARIO = os.path.join(REPO, "scenarios", "paper_turn_double_wishbone.yaml")
CASES = ("realtime100", "realtime500", "lockstep")


def baseline(seconds=5.0, period=1e-3):
    """A bare loop sleeping to absolute deadlines every ``period``: how late it wakes
    (``late``: wake-ups more than a period late; ``episodes``: runs of them after an
    on-time one, the stalls, counted as the simulator counts its ``late_episodes``)."""
    lat = []
    t0 = time.monotonic()
    n = int(seconds / period)
    for k in range(1, n + 1):
        dl = t0 + k * period
        r = dl - time.monotonic()
        if r > 0:
            time.sleep(r)
        lat.append(time.monotonic() - dl)
    flags = [x > period for x in lat]
    lat.sort()
    late = sum(flags)
    return {"wakeups": n, "late": late, "late_fraction": late / n, "episodes": episodes(flags),
            "p50_ms": lat[n // 2] * 1e3, "p99_ms": lat[int(n * 0.99)] * 1e3, "max_ms": lat[-1] * 1e3}


def episodes(late_flags):
    """Runs of True in a sequence of per-deadline lateness flags (a stall makes several
    consecutive deadlines late: one episode)."""
    return sum(f and not (i and late_flags[i - 1]) for i, f in enumerate(late_flags))


def rate_ratio(a, t_a, b, t_b, level=0.95):
    """Ratio of two Poisson rates, a events in exposure t_a over b in t_b, with its
    exact conditional (Clopper-Pearson) interval: given n = a + b, a is binomial with
    p = r_a t_a / (r_a t_a + r_b t_b). (ratio, low, high); b = 0 counts as one event for
    the ratio (as ``late_ratio`` does), high is None (unbounded) when b = 0."""
    from scipy.stats import beta

    n, q = a + b, (1.0 - level) / 2.0
    odds = lambda p: p / (1.0 - p) * t_b / t_a  # noqa: E731
    lo = odds(beta.ppf(q, a, n - a + 1)) if a > 0 else 0.0
    hi = odds(beta.ppf(1.0 - q, a + 1, n - a)) if b > 0 else None
    return (a / t_a) / (max(b, 1) / t_b), lo, hi


def _summary(proc):
    for line in reversed(proc.output().splitlines()):
        if "vehicle_sim summary: " in line:
            return json.loads(line.split("vehicle_sim summary: ", 1)[1])
    raise RuntimeError(f"{proc.name}: no summary line; output:\n{proc.tail()}")


def combine(*runs):
    """One baseline from several bare-loop runs (counts added; p50/p99 of the longest)."""
    n, late = sum(r["wakeups"] for r in runs), sum(r["late"] for r in runs)
    out = dict(max(runs, key=lambda r: r["wakeups"]))
    out.update(wakeups=n, late=late, late_fraction=late / n, episodes=sum(r["episodes"] for r in runs),
               max_ms=max(r["max_ms"] for r in runs), runs=len(runs))
    return out


def realtime_case(publish_rate, duration, subscribe="all", priority=0, baseline_seconds=None, thread=True):
    """The realtime case at ``publish_rate``, bracketed by a bare-loop baseline of
    ``baseline_seconds`` in all (default: as long as the case), half before and half
    after it; ``thread``: the simulator's ``publish_thread``."""
    bs = float(duration if baseline_seconds is None else baseline_seconds)
    before = baseline(bs / 2)
    with testing.RosTestEnv(executor="events") as env:
        keys = STATE_KEYS if subscribe == "all" else ("odom",)
        cols = {k: env.subscribe(topic_name(k, NS), TOPICS[k].type, raw=True) for k in keys}
        sim = env.sim(mode="realtime", physics_rate=1000.0, publish_rate=float(publish_rate),
                      duration=float(duration), start_paused=True, realtime_priority=priority,
                      publish_thread=bool(thread))
        env.wait_for_publishers(*cols.values(), timeout=60)
        env.call(f"{NS}/sim/resume")
        t_start = time.monotonic()
        env.wait_for(lambda: sim.poll() is not None, duration + 60, "the simulator to finish",
                     check_processes=False)
        wall = time.monotonic() - t_start
        s = _summary(sim)
        odom = cols["odom"]
    base = combine(before, baseline(bs / 2))
    # steady part: drop the first and last second
    w = [t for t in odom.received if odom.received[0] + 1.0 <= t <= odom.received[-1] - 1.0] if len(odom) else []
    res = {"publish_rate": publish_rate, "duration": duration,
           "real_time_factor": s["real_time_factor"], "late_tick_fraction": s["late_tick_fraction"],
           "late_ticks": s["late_ticks"], "late_episodes": s["late_episodes"], "ticks": s["ticks"],
           "max_lateness_ms": s["max_lateness_ms"],
           "overruns": s["overruns"], "publish_ms_mean": s.get("publish_ms_mean"),
           "send_max_ms": s.get("send_max_ms"), "publish_thread": bool(thread),
           "physics_wall_s": s.get("physics_wall_s"), "odom_received": len(odom),
           "odom_rate_hz": testing.measured_rate(w), "wall_incl_shutdown": wall,
           "messages_received": sum(len(c) for c in cols.values()), "baseline": base}
    res["late_ratio"] = res["late_tick_fraction"] / max(base["late_fraction"], 1.0 / base["wakeups"])
    # the same comparison by stalls: independent events, so the ratio has an honest interval
    res["stall_ratio"], lo, hi = rate_ratio(res["late_episodes"], res["ticks"], base["episodes"], base["wakeups"])
    res["stall_ratio_interval"] = [lo, hi]
    res["ok"] = abs(res["real_time_factor"] - 1.0) <= 0.002 and res["late_ratio"] <= 1.5
    return res


def physics_only(duration, scenario=SCENARIO):
    """The lockstep closed loop of ``scenario`` in this process, no ROS: (real-time factor
    of the time inside Simulator.step, real-time factor of the whole loop)."""
    from ..config import scenario as S
    from ..sim.session import Initial, Session, SessionConfig
    from ..sim.simulator import Command, Simulator
    from ..testing.offline import readout_observation

    sc = S.load(scenario)
    sim = Simulator(S.resolve_vehicle(sc.vehicle, sc.base_dir, "vehicle"), terrain=sc.terrain(),
                    dt=1.0 / sc.physics_rate, integrator=sc.integrator)
    drv = sc.make_driver()
    drv.reset()

    def answer(s):
        # the driver's view as testing.offline.run_offline reads it (the readout, no dict)
        c = drv.update(readout_observation(s.sim, s.t_ns, s.sim.readout()))
        s.receive(Command(**c.as_dict()), s.t_ns)

    ini = sc.initial
    session = Session(sim, SessionConfig(physics_rate=sc.physics_rate, publish_rate=100.0, control_rate=100.0,
                                         mode="lockstep", duration=float(duration)),
                      Initial(ini.x, ini.y, ini.yaw, ini.speed, ini.gear))
    t0 = time.perf_counter()
    session.run(answer)
    wall = time.perf_counter() - t0
    sim_s = session.counters.simulated_ns / 1e9
    return sim_s / session.counters.physics_s, sim_s / wall


def lockstep_case(duration, control_rate=100.0, scenario=SCENARIO, collect=True, composed=False):
    """Lockstep with the driver node; ``collect``: odometry also collected in this process;
    ``composed``: the driver in the simulator's process (vehicle_sim.ros.container)."""
    with testing.RosTestEnv(executor="events") as env:
        odom = env.subscribe(topic_name("odom", NS), TOPICS["odom"].type, raw=True) if collect else None
        comp = [env.driver_component(scenario, control_rate=float(control_rate))] if composed else []
        sim = env.sim(scenario, mode="lockstep", control_rate=float(control_rate),
                      publish_rate=float(control_rate), duration=float(duration), start_paused=True,
                      peers={"odom": 1, "command": 1}, compose=comp)
        drv = None if composed else env.driver(scenario, control_rate=float(control_rate))
        env.wait_for(lambda: env.node.count_publishers(topic_name("command", NS)) >= 1, 60, "the driver's publisher")
        env.wait_for(lambda: env.node.count_subscribers(topic_name("odom", NS)) >= 1 + collect, 60,
                     "the subscriptions of odometry")
        env.call(f"{NS}/sim/resume", timeout=60)
        t0 = time.monotonic()
        env.wait_for(lambda: sim.poll() is not None, 600, "the simulator to finish", check_processes=False)
        wall = time.monotonic() - t0
        s = _summary(sim)
        if drv is not None:
            drv.stop()
        n = max(1, s["ticks"])
        res = {"control_rate": control_rate, "duration": duration, "real_time_factor": s["real_time_factor"],
               "wall": s["wall"], "wall_incl_shutdown": wall, "periods": s["ticks"],
               "period_wall_ms": 1e3 * s["wall"] / n, "resends": s["lockstep_resends"],
               "odom_received": len(odom) if collect else None,
               "period_ms": {k: s.get(f"lockstep_{k}_ms") for k in ("physics", "publish", "advance", "wait")}}
        return res


def transport_floor(n=2000):
    """Round trip of an odometry message between this process and an echo process
    (:mod:`vehicle_sim.ros.bench_transport`): the least a lockstep period can cost beyond
    the physics with an external rclpy controller, on this machine now."""
    from ..ros import bench_transport

    with testing.RosTestEnv(executor="events") as env:
        return bench_transport.round_trip(env, n)


def lockstep_figures(duration, repeat, collect=True, log=print):
    """Lockstep and physics-only runs in alternation; the best of each and their ratio."""
    runs, phys, comp = [], [], []
    for _ in range(repeat):
        phys.append(physics_only(duration))
        runs.append(lockstep_case(duration, collect=collect))
        comp.append(lockstep_case(duration, collect=collect, composed=True))
        for r, what in ((runs[-1], "external controller"), (comp[-1], "composed controller")):
            log(f"lockstep  {what} at 100 Hz, {duration:g} s simulated in {r['wall']:.2f} s: "
                f"real-time factor {r['real_time_factor']:.2f}, {r['period_wall_ms']:.3f} ms per control period "
                f"(physics {r['period_ms']['physics']:.3f}, publishing {r['period_ms']['publish']:.3f}, waiting "
                f"for the command {r['period_ms']['wait']:.3f})")
        log(f"          physics-only in this process: real-time factor {phys[-1][0]:.2f} (with the driver, no "
            f"ROS: {phys[-1][1]:.2f})")
    floor = transport_floor()
    log(f"transport floor: an odometry round trip between two rclpy processes takes {floor['median_ms']:.3f} ms "
        f"(median; mean {floor['mean_ms']:.3f}, p90 {floor['p90_ms']:.3f})")
    best = max(r["real_time_factor"] for r in runs)
    best_phys = max(p[0] for p in phys)
    fraction = best / best_phys
    # the simulator's own split: physics over the whole control period, same processes
    shares = [r["period_ms"]["physics"] / r["period_wall_ms"] for r in runs if r["period_ms"]["physics"]]
    # the best fraction an external rclpy controller allows: the physics of a period over the
    # physics plus one bare round trip (no Python of the simulator's or the controller's own)
    physics_ms = 1e3 / (runs[0]["control_rate"] * best_phys)
    bound = physics_ms / (physics_ms + floor["median_ms"])
    # each lockstep run over the physics-only run just before it: on a VM whose speed drifts
    # by a third within minutes (14.8 to 23 physics-only here in one session), the best of
    # each can come from different states of the machine; the median pair is the steadier
    paired = [r["real_time_factor"] / p[0] for r, p in zip(runs, phys)]
    paired_median = statistics.median(paired)
    log(f"lockstep fraction of physics {fraction:.3f} (run by run: median {paired_median:.3f}, "
        f"{min(paired):.3f} to {max(paired):.3f}); with nothing but the bare round trip beyond the physics "
        f"({physics_ms:.3f} + {floor['median_ms']:.3f} ms) it would be {bound:.3f}")
    best_comp = max(r["real_time_factor"] for r in comp)
    comp_paired = statistics.median(r["real_time_factor"] / p[0] for r, p in zip(comp, phys))
    # the physics' share of the node's control period, both inside one run (no drift between them)
    comp_shares = [r["period_ms"]["physics"] / r["period_wall_ms"] for r in comp if r["period_ms"]["physics"]]
    log(f"lockstep with the driver composed into the simulator's process (vsim launch --compose): fraction "
        f"of physics {best_comp / best_phys:.3f} (run by run: median {comp_paired:.3f}); the physics' share of "
        f"the node's control period: composed {max(comp_shares, default=0.0):.3f}, external "
        f"{max(shares, default=0.0):.3f}")
    return {"lockstep_rtf": round(best, 3), "lockstep_fraction_of_physics": round(fraction, 3),
            "lockstep_physics_rtf": round(best_phys, 3),
            "lockstep_fraction_paired_median": round(paired_median, 3),
            "lockstep_physics_share_in_node": round(max(shares), 3) if shares else None,
            "lockstep_runs": [round(r["real_time_factor"], 3) for r in runs],
            "lockstep_physics_runs": [round(p[0], 3) for p in phys],
            "lockstep_period_ms": {k: round(min(r["period_ms"][k] for r in runs), 4)
                                   for k in ("physics", "publish", "wait")},
            "lockstep_composed_rtf": round(best_comp, 3),
            "lockstep_composed_fraction_of_physics": round(best_comp / best_phys, 3),
            "lockstep_composed_fraction_paired_median": round(comp_paired, 3),
            "lockstep_composed_runs": [round(r["real_time_factor"], 3) for r in comp],
            "lockstep_composed_physics_share_in_node": round(max(comp_shares), 3) if comp_shares else None,
            "lockstep_collector": collect,
            "lockstep_transport_floor_ms": round(floor["median_ms"], 4),
            "lockstep_fraction_transport_bound": round(bound, 3)}


def realtime_figures(seconds, baseline_seconds, rates=(100, 500), subscribe="all", priority=0, log=print,
                     thread=True):
    out = {}
    for rate in rates:
        r = realtime_case(rate, seconds, subscribe, priority, baseline_seconds, thread)
        b = r["baseline"]
        log(f"realtime  1 kHz physics, {rate} Hz publishing, {seconds:g} s: real-time factor "
            f"{r['real_time_factor']:.5f}, late ticks {r['late_tick_fraction']:.3%} ({r['late_ticks']}/{r['ticks']}, "
            f"max lateness {r['max_lateness_ms']:.1f} ms, {r['overruns']} overruns), bare loop late "
            f"{b['late_fraction']:.3%} ({b['late']}/{b['wakeups']}) -> late ratio {r['late_ratio']:.2f}; stalls: "
            f"{r['late_episodes']} against the bare loop's {b['episodes']} -> stall ratio {r['stall_ratio']:.2f} "
            f"(95 % interval {_interval(r['stall_ratio_interval'])}); "
            f"{r['publish_ms_mean']:.3f} ms per publish, odom {r['odom_rate_hz']:.2f} Hz received "
            f"-> {'OK' if r['ok'] else 'MISSED TARGET'}")
        out[f"realtime_rtf_{rate}"] = round(r["real_time_factor"], 5)
        out[f"late_ratio_{rate}"] = round(r["late_ratio"], 3)
        out[f"stall_ratio_{rate}"] = round(r["stall_ratio"], 3)
        out[f"stall_ratio_{rate}_interval"] = [None if v is None else round(v, 3) for v in r["stall_ratio_interval"]]
        out[f"realtime_{rate}"] = {k: (round(v, 5) if isinstance(v, float) else v) for k, v in r.items()
                                   if k not in ("baseline", "ok", "stall_ratio_interval")}
        out[f"realtime_{rate}"]["baseline_late_fraction"] = round(b["late_fraction"], 5)
        out[f"realtime_{rate}"]["baseline_episodes"] = b["episodes"]
    return out


def _interval(iv):
    lo, hi = iv
    return f"{lo:.2f}-{'inf' if hi is None else f'{hi:.2f}'}"


def add_arguments(ap):
    """This benchmark's options (``tools/bench.py`` adds them to its own)."""
    g = ap.add_argument_group("ROS benchmark (tools/bench_nodes.py)")
    g.add_argument("--realtime-seconds", type=float, default=30.0,
                   help="s per realtime case (default 30; the issue's figure is over 60: --realtime-seconds 60)")
    g.add_argument("--baseline-seconds", type=float, default=None,
                   help="s of the bare sleep loop around each realtime case, half before and half after "
                        "(default: the case's duration)")
    g.add_argument("--lockstep-seconds", type=float, default=20.0, help="s simulated per lockstep run (default 20)")
    g.add_argument("--lockstep-repeat", type=int, default=3, help="lockstep / physics-only runs (default 3)")
    g.add_argument("--no-lockstep-collector", action="store_true",
                   help="lockstep without this process collecting odometry (the driver alone)")
    g.add_argument("--ros-cases", default=",".join(CASES), help=f"subset of {','.join(CASES)}")
    g.add_argument("--subscribe", choices=("all", "odom"), default="all",
                   help="realtime cases: subscribe to every state topic (default) or odom only")
    g.add_argument("--no-publish-thread", action="store_true",
                   help="realtime: the simulator sends from its loop (publish_thread:=false), not a sender thread")
    g.add_argument("--realtime-priority", type=int, default=0,
                   help="SCHED_FIFO priority for the simulator's loop (0 = normal scheduling, the default)")


def figures(args, log=None):
    """The ROS figures for ``make bench``'s JSON line (``args``: from :func:`add_arguments`)."""
    log = log or (lambda m: print(m, flush=True))
    cases = [c for c in args.ros_cases.split(",") if c]
    bad = [c for c in cases if c not in CASES]
    if bad:
        raise SystemExit(f"--ros-cases: unknown {bad}; expected some of {','.join(CASES)}")
    out = {}
    rates = tuple(int(c[len("realtime"):]) for c in cases if c.startswith("realtime"))
    if rates:
        out.update(realtime_figures(args.realtime_seconds, args.baseline_seconds, rates, args.subscribe,
                                    args.realtime_priority, log, not args.no_publish_thread))
    if "lockstep" in cases:
        out.update(lockstep_figures(args.lockstep_seconds, args.lockstep_repeat, not args.no_lockstep_collector,
                                    log))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    add_arguments(ap)
    a = ap.parse_args(argv)
    out = {"machine": {"cpus": os.cpu_count(), "loadavg_start": os.getloadavg()}}
    out.update(figures(a))
    out["machine"]["loadavg_end"] = os.getloadavg()
    out["targets"] = {"realtime_rtf": "1.000 +- 0.002", "late_ratio": "<= 1.5",
                      "lockstep_fraction_of_physics": ">= 0.6"}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
