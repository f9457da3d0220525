"""Which stamps the simulator publishes on each state stream, and whether a recording's
streams hold every one of them.

The simulator publishes each state stream (odometry, tyre states, /tf, /clock, ...) at
every publish instant, k * physics_rate / publish_rate steps, whatever the mode (a
realtime catch-up publishes every instant it passes); in lockstep the partial streams
(``sim.topics.TOPICS[key].partial``: odometry, powertrain state, /clock) also at every
control instant, and a period whose command is late is re-sent with the same stamp. So
the stamps a stream should hold between two instants are known from the run's rates,
and a recording that lacks some (a recorder that fell behind, joined late, was stopped)
can be told from one that does not, without guessing from the spacing of the stamps.

The rates come from the recording's metadata: the simulator node's parameters
(``vehicle_sim.sim_node``, recorded by ``vsim record`` / ``vsim launch``), else the
configuration of an in-process session (``vehicle_sim`` record, ``config``).

:func:`stream_report` checks a stream between its own first and last stamps (a
recording started after the simulation, or stopped before its end, is not a gap);
whether a recording covers a whole run (from t = 0 to the duration) is
``covers_run``. A simulation reset (``~/reset``) starts the stamps again from 0: the
stamps are compared as a set, so a reset run's second part is checked only where it goes
beyond the first.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from .topics import TOPICS

NS = 1_000_000_000


@dataclass(frozen=True)
class RunRates:
    physics_rate: float
    publish_rate: float
    control_rate: float
    lockstep: bool
    duration: float | None = None       # s of simulation time, None or 0: until stopped


def run_rates(reader):
    """The RunRates of a recording (a ``vehicle_sim.bag.BagReader``) from its metadata,
    or None."""
    for name, key in (("vehicle_sim.sim_node", "parameters"), ("vehicle_sim", "config")):
        rec = reader.metadata(name) or {}
        try:
            p = json.loads(rec.get(key) or "{}")
        except ValueError:
            continue
        try:
            physics, publish = float(p["physics_rate"]), float(p["publish_rate"])
        except (KeyError, TypeError, ValueError):
            continue
        control = p.get("control_rate")
        control = float(control) if control not in (None, 0, 0.0) else publish
        duration = p.get("duration")
        return RunRates(physics, publish, control, p.get("mode") == "lockstep",
                        float(duration) if duration else None)
    return None


def stream_key(topic, namespace=None):
    """The catalogue key of a recorded topic that is a state stream (``/vehicle/odom`` ->
    ``odom``, ``/tf`` -> ``tf``), or None."""
    for key, t in TOPICS.items():
        if not t.state:
            continue
        if t.name.startswith("/"):
            if topic == t.name:
                return key
        elif topic.rsplit("/", 1)[-1] == t.name and (namespace is None or topic == f"{namespace.rstrip('/')}/{t.name}"):
            return key
    return None


def expected_stamps(rates, key, t0_ns, t1_ns):
    """The stamps (ns) the stream ``key`` has in [t0_ns, t1_ns]: its publish instants and,
    in lockstep for a partial stream, the control instants."""
    dt = int(round(NS / rates.physics_rate))
    periods = [int(round(rates.physics_rate / rates.publish_rate)) * dt]
    if rates.lockstep and TOPICS[key].partial:
        periods.append(int(round(rates.physics_rate / rates.control_rate)) * dt)
    out = [np.arange(-(-t0_ns // p) * p, t1_ns + 1, p, dtype=np.int64) for p in periods]
    return out[0] if len(out) == 1 else np.union1d(*out)


@dataclass(frozen=True)
class StreamReport:
    topic: str
    expected: int               # stamps between the stream's first and last
    recorded: int               # distinct stamps recorded there
    missing: np.ndarray         # the expected stamps not recorded (ns)
    unexpected: int             # recorded stamps that are no instant of the run
    first_ns: int
    last_ns: int

    @property
    def complete(self):
        return len(self.missing) == 0 and self.unexpected == 0

    def covers_run(self, rates):
        """From t = 0 to the run's duration (when it has one)."""
        end = rates.duration
        return self.first_ns == 0 and (not end or self.last_ns >= int(round(end * NS)) - expected_period(rates))

    def describe(self):
        if self.complete:
            return f"{self.topic}: all {self.expected} messages"
        parts = []
        if len(self.missing):
            m = self.missing / NS
            where = f"at {m[0]:.3f} s" if len(m) == 1 else f"the first at {m[0]:.3f} s, the last at {m[-1]:.3f} s"
            parts.append(f"{len(m)} of {self.expected} missing ({where})")
        if self.unexpected:
            parts.append(f"{self.unexpected} stamped off the run's instants")
        return f"{self.topic}: " + "; ".join(parts)


def expected_period(rates):
    return int(round(rates.physics_rate / rates.publish_rate)) * int(round(NS / rates.physics_rate))


def check_stamps(topic, key, stamps_ns, rates, t0_ns=None, t1_ns=None):
    """StreamReport of one stream's stamps over [t0_ns, t1_ns] (default: its own first
    and last stamps)."""
    got = np.unique(np.asarray(stamps_ns, np.int64))
    if not len(got):
        return StreamReport(topic, 0, 0, np.zeros(0, np.int64), 0, 0, 0)
    t0 = int(got[0]) if t0_ns is None else int(t0_ns)
    t1 = int(got[-1]) if t1_ns is None else int(t1_ns)
    want = expected_stamps(rates, key, t0, t1)
    inside = got[(got >= t0) & (got <= t1)]
    return StreamReport(topic, len(want), len(inside), np.setdiff1d(want, inside),
                        int(len(np.setdiff1d(inside, want))), int(got[0]), int(got[-1]))


def stream_report(reader, topic, rates=None):
    """StreamReport of a recorded state stream (None if the topic is none, or the rates
    are not in the recording's metadata)."""
    rates = rates or run_rates(reader)
    key = stream_key(topic)
    if rates is None or key is None or topic not in reader.topics:
        return None
    # only the header's stamp is decoded (a stream without a header: the log times)
    return check_stamps(topic, key, reader.columns(topic, fields=["header.stamp"])["stamp"], rates)
