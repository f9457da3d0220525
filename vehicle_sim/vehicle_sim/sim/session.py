"""A closed-loop simulation session: the Simulator, the instants of its clock and the
rules for the driver's command. ROS-free: the simulator node (whichever pacing loop it
runs), resim, the example maker and offline runs all step through this one class, so
they step alike by construction.

Time is integer nanoseconds, t = k dt_ns after k physics steps since the last reset.

* **Instants.** Publish instants every ``steps_per_pub`` steps, control instants every
  ``steps_per_ctl`` steps. :meth:`Session.advance` steps in pieces that end at every
  publish instant (in lockstep also at every control instant, and at the duration): the
  full state is published at a publish instant, the partial state (clock, powertrain,
  odometry; ``topics.PARTIAL_KEYS``) at a lockstep control instant between them.
* **Duration.** With ``duration`` > 0 the last piece ends at it; the state there is
  published in full and the session stops.
* **Commands.** :meth:`Session.receive` validates a command (``Command.validate``); an
  invalid one is never applied (counted as rejected, by field). In ``lockstep`` a
  command answers the period starting at t_k only when stamped exactly t_k, and only the
  first such command does (valid or not): later ones with the same stamp, and earlier
  stamps within ``command_max_age``, are stale (counted, not applied). An invalid answer
  still answers: the period runs with the command in force. In ``realtime`` and
  ``fast`` a valid command is applied on arrival.
* **Command stamps** (every mode). A stamp ahead of the simulation time t, by any
  amount, or more than ``command_max_age`` behind it is rejected like a bad value
  (field ``header.stamp``, counted, never applied). In ``realtime`` and ``fast`` a stamp
  of 0 (unset, as many publishers send) or None means "now" and is accepted; in
  ``lockstep`` 0 is a stamp like any other (it answers only the period at t = 0: stale
  within ``command_max_age``, rejected after), and the first such command after t = 0
  is reported once (``SessionEvents.zero_stamp``).
* **Watchdog.** Checked before each piece: without a valid command for more than
  ``command_timeout`` (simulation time, counted from the reset too) the safe command is
  applied (pedals of ``safe_command``; its gear and steering-wheel angle, or the last
  valid ones where those are None). The next valid command releases it.
* **Model errors.** A ``ModelError`` while stepping is counted and reported; then the
  session pauses (``on_model_error="pause"``), stops with exit code 3 (``"exit"``) or
  re-raises (``"raise"``).
"""

from __future__ import annotations

import math
import time
from collections import Counter
from dataclasses import dataclass, field

from ..core.model import ModelError
from .outputs import StateValues
from .simulator import Command, CommandError

NS_PER_S = 1_000_000_000
MODES = ("realtime", "fast", "lockstep")
ON_MODEL_ERROR = ("pause", "exit", "raise")
#: outcomes of Session.receive
APPLIED, STALE, REJECTED = "applied", "stale", "rejected"
#: the field named when a command's stamp is rejected
STAMP_FIELD = "header.stamp"


class SessionError(ValueError):
    """An invalid session configuration; the message names the field and the value."""


@dataclass(frozen=True)
class SafeCommand:
    """The command the watchdog applies; gear / steering_wheel_angle None keep the last valid one."""

    throttle: float = 0.0
    brake: float = 0.5
    clutch: float = 1.0
    gear: int | None = None
    steering_wheel_angle: float | None = None

    def command(self, last):
        """The safe command after ``last`` (the last valid command)."""
        return Command(float(self.throttle), float(self.brake), float(self.clutch),
                       last.gear if self.gear is None else int(self.gear),
                       last.steering_wheel_angle if self.steering_wheel_angle is None
                       else float(self.steering_wheel_angle))

    @classmethod
    def from_dict(cls, d):
        """From a scenario's ``safe_command`` mapping (missing keys: the defaults)."""
        return cls(**{k: d[k] for k in ("throttle", "brake", "clutch", "gear", "steering_wheel_angle") if k in d})


@dataclass(frozen=True)
class Initial:
    """Initial state: CG position (m) and heading (rad) in odom, speed (m/s) along it, gear."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    speed: float = 0.0
    gear: int = 0

    @classmethod
    def from_dict(cls, d):
        """From a mapping with (some of) the keys x, y, yaw, speed, gear."""
        return cls(*(float(d.get(k, 0.0)) for k in ("x", "y", "yaw", "speed")), int(d.get("gear", 0)))


@dataclass(frozen=True)
class SessionConfig:
    physics_rate: float = 1000.0        # Hz
    publish_rate: float = 100.0         # Hz, state topics
    control_rate: float | None = None   # Hz, lockstep control period; None: publish_rate
    mode: str = "lockstep"              # realtime | fast | lockstep (the command rules; pacing is the caller's)
    duration: float = 0.0               # s of simulation time, then stop; 0: no end
    command_timeout: float = 0.5        # s of simulation time without a valid command -> safe command
    safe_command: SafeCommand = SafeCommand()
    on_model_error: str = "raise"       # pause | exit | raise
    command_max_age: float = 0.5        # s of simulation time a command's stamp may lag (older: rejected)


@dataclass
class Counters:
    """What a session counted since it was made (or ``clear_counters()``); a reset keeps them."""

    received: int = 0               # commands handed to receive()
    rejected: int = 0               # of which invalid: a value or the stamp (never applied)
    stale: int = 0                  # of which not for this period (lockstep: an earlier answer or a repeat)
    rejected_by_field: Counter = field(default_factory=Counter)
    last_rejection: str = ""
    watchdog_engagements: int = 0
    model_errors: int = 0
    publishes: int = 0              # publish() calls (full or partial)
    simulated_ns: int = 0           # simulation time stepped (over every reset)
    physics_s: float = 0.0          # wall time spent in Simulator.step (the physics' own cost)


class SessionEvents:
    """What a session reports while it runs; override to log (the defaults do nothing)."""

    def command_rejected(self, session, error):
        """``error``: the CommandError (field, value, why; field "header.stamp" for a stamp)."""

    def zero_stamp(self, session):
        """Lockstep: the first command stamped 0 (unset) after t = 0, which answers no
        period (once per session)."""

    def watchdog_engaged(self, session, safe, error):
        """``safe``: the safe command; ``error``: a CommandError if it was invalid (not applied), else None."""

    def watchdog_released(self, session):
        pass

    def duration_reached(self, session):
        pass

    def model_error(self, session, error):
        """Called before the ``on_model_error`` policy acts."""


def _rate(name, v):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise SessionError(f"{name} = {v!r}: expected a number > 0")
    return float(v)


class Session:
    """The closed loop around a :class:`~vehicle_sim.sim.simulator.Simulator`.

    ``publish(full)`` is called at each publish instant (and by :meth:`publish`); it reads
    the state through ``session.outputs.values(session.k, session.t_ns, ...)``.
    A pacing loop calls :meth:`advance` with the physics steps that are due (realtime:
    possibly several publish periods at once to catch up); a lockstep loop waits for
    :attr:`answered` and calls :meth:`advance_period`; without a transport,
    :meth:`run` closes the loop over a controller callback.
    """

    def __init__(self, sim, config=SessionConfig(), initial=Initial(), *, publish=None, events=None):
        c = config
        if c.mode not in MODES:
            raise SessionError(f"mode = {c.mode!r}: expected one of {', '.join(MODES)}")
        if c.on_model_error not in ON_MODEL_ERROR:
            raise SessionError(f"on_model_error = {c.on_model_error!r}: expected one of {', '.join(ON_MODEL_ERROR)}")
        physics = _rate("physics_rate", c.physics_rate)
        publish_rate = _rate("publish_rate", c.publish_rate)
        control = publish_rate if c.control_rate is None else _rate("control_rate", c.control_rate)
        for name, r in (("publish_rate", publish_rate), ("control_rate", control)):
            ratio = physics / r
            if r > physics or abs(ratio - round(ratio)) > 1e-9:
                raise SessionError(f"{name} = {r!r}: must divide the physics rate {physics:g} Hz "
                                   f"into a whole number of steps")
        dt_ns = NS_PER_S / physics
        if abs(dt_ns - round(dt_ns)) > 1e-6:
            raise SessionError(f"physics_rate = {physics!r}: the step must be a whole number of nanoseconds")
        self.sim = sim
        self.config = c
        self.mode = c.mode
        self.lockstep = c.mode == "lockstep"
        self.physics_rate, self.publish_rate, self.control_rate = physics, publish_rate, control
        self.dt_ns = int(round(dt_ns))
        self.dt = self.dt_ns / NS_PER_S
        self.steps_per_pub = int(round(physics / publish_rate))
        self.steps_per_ctl = int(round(physics / control))
        # dynamic (the node changes them with its parameters)
        self.duration_ns = int(round(float(c.duration) * NS_PER_S))
        self.command_timeout_ns = int(round(float(c.command_timeout) * NS_PER_S))
        self.command_max_age_ns = int(round(float(c.command_max_age) * NS_PER_S))
        self.safe = c.safe_command
        self.on_model_error = c.on_model_error

        #: called ``(session)`` at every control instant before the steps after it (realtime,
        #: fast: a low-level controller turning set-points into commands); while it is set,
        #: pieces also end at the control instants
        self.on_control_instant = None
        self.outputs = StateValues(sim, self.dt)
        self._publish = publish if publish is not None else (lambda full: None)
        self.events = events if events is not None else SessionEvents()
        self.counters = Counters()
        self.paused = False
        self.stopped = False
        self.exit_code = 0
        self.model_error = ""
        self._zero_stamp_warned = False
        self.reset(initial)

    # ------------------------------------------------------------------ state
    def reset(self, initial=None):
        """The simulator back to ``initial`` (default: the last one) at t = 0; the command
        rules start again (no command yet, watchdog counting from now). Counters, the
        pause and stop flags and the last model error are kept. May raise CommandError."""
        if initial is not None:
            self.initial = initial
        i = self.initial
        self.sim.reset(i.x, i.y, i.yaw, i.speed, i.gear)
        self.k = 0                    # physics steps since the reset
        self.t_ns = 0
        self.last_valid = self.sim.command
        self.last_cmd_ns = 0          # time of the last valid command (or of the reset)
        self.got_command = False
        self.watchdog_active = False
        self._answered_for = None     # lockstep: the stamp answered by a command
        self.published_k = None       # step of the last full publish
        self.outputs.reset()

    def clear_counters(self):
        self.counters = Counters()
        self.model_error = ""

    @property
    def answered(self):
        """Lockstep: a command stamped t_k has answered the current period."""
        return self._answered_for == self.t_ns

    @property
    def command_age_ns(self):
        return self.t_ns - self.last_cmd_ns

    def stop(self):
        self.stopped = True

    # ---------------------------------------------------------------- commands
    def receive(self, cmd, stamp_ns=None):
        """A driver command (a :class:`Command`) arriving now, stamped ``stamp_ns``
        (lockstep: required); returns APPLIED, STALE or REJECTED (see the module
        docstring, "Command stamps")."""
        cn = self.counters
        cn.received += 1
        if self.lockstep and stamp_ns == 0 and self.t_ns > 0 and not self._zero_stamp_warned:
            self._zero_stamp_warned = True
            self.events.zero_stamp(self)
        stamp_error = self._stamp_error(stamp_ns)
        if stamp_error is not None:
            return self._reject(stamp_error)
        if self.lockstep and (stamp_ns != self.t_ns or self.answered):
            cn.stale += 1
            return STALE
        try:
            self.sim.set_command(cmd)            # validated first: a bad command changes nothing
        except CommandError as e:
            if self.lockstep:
                self._answered_for = self.t_ns     # answered (badly): the period runs with the held command
            return self._reject(e)
        self.last_valid = cmd
        self.last_cmd_ns = self.t_ns
        self.got_command = True
        if self.watchdog_active:
            self.watchdog_active = False
            self.events.watchdog_released(self)
        if self.lockstep:
            self._answered_for = self.t_ns
        return APPLIED

    def _stamp_error(self, stamp_ns):
        """The CommandError of a stamp ahead of simulation time or more than
        ``command_max_age`` behind it, else None. Realtime and fast: None and 0 (unset,
        as many publishers send) mean "now"."""
        if stamp_ns is None or (stamp_ns == 0 and not self.lockstep):
            return None
        t = self.t_ns
        if stamp_ns > t:
            return CommandError(STAMP_FIELD, stamp_ns / NS_PER_S,
                                f"{(stamp_ns - t) / NS_PER_S:.9g} s ahead of the simulation time {t / NS_PER_S:.9g} s "
                                f"(stamp commands with simulation time, use_sim_time:=true"
                                f"{'' if self.lockstep else ', or leave the stamp 0 for now'})")
        if t - stamp_ns > self.command_max_age_ns:
            return CommandError(STAMP_FIELD, stamp_ns / NS_PER_S,
                                f"{(t - stamp_ns) / NS_PER_S:.9g} s behind the simulation time {t / NS_PER_S:.9g} s, "
                                f"more than command_max_age = {self.command_max_age_ns / NS_PER_S:g} s")
        return None

    def _reject(self, e):
        cn = self.counters
        cn.rejected += 1
        cn.rejected_by_field[e.field] += 1
        cn.last_rejection = str(e)
        self.events.command_rejected(self, e)
        return REJECTED

    def _check_watchdog(self):
        if not self.watchdog_active and self.t_ns - self.last_cmd_ns > self.command_timeout_ns:
            self.watchdog_active = True
            self.counters.watchdog_engagements += 1
            safe = self.safe.command(self.last_valid)
            error = None
            try:
                self.sim.set_command(safe)
            except CommandError as e:
                error = e
            self.events.watchdog_engaged(self, safe, error)

    # ---------------------------------------------------------------- stepping
    def publish(self, full=True):
        """Publish the state at the current step: every state topic (full) or the partial ones."""
        self.counters.publishes += 1
        if full:
            self.published_k = self.k
        self._publish(full)

    def advance(self, n):
        """``n`` physics steps (fewer if the session stops), publishing at the instants
        passed and checking the watchdog before each piece. False after a model error."""
        spp, spc, dt_ns = self.steps_per_pub, self.steps_per_ctl, self.dt_ns
        while n > 0 and not self.stopped:
            m = min(n, spp - self.k % spp)
            if self.lockstep or self.on_control_instant is not None:
                m = min(m, spc - self.k % spc)
            if self.on_control_instant is not None and self.k % spc == 0:
                self.on_control_instant(self)
            if self.duration_ns:
                m = min(m, max(1, (self.duration_ns - self.t_ns + dt_ns - 1) // dt_ns))
            self._check_watchdog()
            t0 = time.perf_counter()
            try:
                self.sim.step(m)
            except ModelError as e:
                self._on_model_error(e)
                return False
            finally:
                self.counters.physics_s += time.perf_counter() - t0
            self.k += m
            self.t_ns = self.k * dt_ns
            self.counters.simulated_ns += m * dt_ns
            n -= m
            if self.k % spp == 0:
                self.publish(full=True)
            elif self.lockstep and self.k % spc == 0:
                self.publish(full=False)
            if self.duration_ns and self.t_ns >= self.duration_ns:
                if self.k % spp:
                    self.publish(full=True)
                self.events.duration_reached(self)
                self.stopped = True
        return True

    def advance_period(self):
        """One control period (the lockstep step once the period is answered)."""
        self._answered_for = None
        return self.advance(self.steps_per_ctl)

    def _on_model_error(self, e):
        self.counters.model_errors += 1
        self.model_error = str(e)
        self.events.model_error(self, e)
        if self.on_model_error == "raise":
            raise e
        if self.on_model_error == "exit":
            self.exit_code = 3
            self.stopped = True
        else:
            self.paused = True

    def run(self, controller):
        """The closed loop without a transport: the state at t = 0 is published (unless it
        was), then at every control instant ``controller(session)`` hands the period's
        command(s) to :meth:`receive` (stamped ``session.t_ns`` in lockstep) and one control
        period is stepped; until the duration, :meth:`stop`, or a model error."""
        if self.published_k is None:
            self.publish(full=True)
        while not self.stopped and not self.paused:
            controller(self)
            if not self.advance_period():
                break
        return self
