"""Where a procedure's car is simulated: the backend interface and the in-process backend.

A procedure never touches the simulator directly. It asks a *backend* for

    reset(speed, gear, x, y, yaw) -> Sample     settled at rest, then rolling at ``speed``
    step(command) -> Sample                      hold ``command`` for one control period
    sample() -> Sample                           the current instant
    snapshot() / restore(snap)                   save and return to a state (branching runs)
    vehicle, period, t

and a :class:`Sample` carries every channel of one instant (SI units, REP 103 axes)
plus the :class:`vehicle_sim.drivers.Observation` a driver reads. The in-process
backend (:class:`InProcess`) wraps :class:`vehicle_sim.sim.simulator.Simulator`:
deterministic, as fast as the core allows.

The ROS backend (:class:`vehicle_sim.ros.proving_backend.RosLockstep`, ``vsim test
... --ros``) runs the same members through the ROS graph: the simulator node in lockstep
in its own process, commands published stamped for each period, samples built from the
state messages (:func:`outputs_from_messages`); its results equal the in-process ones.
Pass a factory ``backend=lambda vehicle: MyBackend(vehicle)`` to any procedure.

A user's own controller (``--controller CMD``) drives the procedures whose driver
follows a path at a speed (iso4138, iso3888_2): their controllers carry a :class:`Task`
(``controller.task``), and a backend with ``external_controller`` True is given the task
instead of the command (``step_task``): it publishes the task, and the user's controller
answers it with the command (vehicle_sim_msgs/msg/DrivingTask). Procedures whose input
is prescribed (a steer or pedal program) have no task: :func:`drive` refuses them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config import vehicle as C
from ..core import terrain as terrain_mod
from ..drivers import Command, observation
from ..sim.simulator import Command as SimCommand
from ..sim.simulator import Simulator

CORNERS = ("fl", "fr", "rl", "rr")
#: keys of ``Simulator.outputs()`` that would carry a steering-wheel torque once a steering
#: system exists; the first one present is used (N m, + turning the wheel left)
STEERING_TORQUE_KEYS = ("steering_wheel_torque", "steering_torque")

#: per-wheel channels: sample key suffix, outputs key, unit
WHEEL_CHANNELS = (("steer", "steer_angle", "rad"), ("slip_angle", "slip_angle", "rad"),
                  ("fz", "vertical_load", "N"), ("fy", "lateral_force", "N"),
                  ("fx", "longitudinal_force", "N"), ("kappa", "longitudinal_slip", "1"),
                  ("camber", "camber_angle", "rad"), ("spin", "wheel_spin_rate", "rad/s"),
                  ("travel", "wheel_travel", "m"), ("beta", "beta", "rad"),
                  ("sliding", "sliding", "1"), ("brake_torque", "brake_torque", "N m"))

UNITS = {"t": "s", "x": "m", "y": "m", "yaw": "rad", "roll": "rad", "pitch": "rad", "vx": "m/s",
         "vy": "m/s", "speed": "m/s", "yaw_rate": "rad/s", "ax": "m/s^2", "ay": "m/s^2",
         "sideslip": "rad", "swa": "rad", "throttle": "1", "brake": "1", "gear": "1",
         "engine_speed": "rad/s", "steering_torque": "N m"}
for _c in CORNERS:
    for _k, _o, _u in WHEEL_CHANNELS:
        UNITS[f"{_k}_{_c}"] = _u
#: per wheel: (sample key, outputs key) of each of its channels
_WHEEL_SAMPLE_KEYS = tuple(tuple((f"{k}_{c}", ok) for k, ok, _ in WHEEL_CHANNELS) for c in CORNERS)


def resolve_vehicle(vehicle):
    """A :class:`vehicle_sim.core.vehicle.Vehicle`, a file path or a shipped vehicle name."""
    if not isinstance(vehicle, str):
        return vehicle
    import os
    if os.sep in vehicle or vehicle.endswith((".yaml", ".yml")):
        if not os.path.isfile(vehicle):
            raise FileNotFoundError(f"vehicle: {vehicle!r}: no such file")
        return C.load_vehicle(vehicle)
    path = os.path.join(C.VEHICLE_DIR, vehicle + ".yaml")
    if not os.path.isfile(path):
        shipped = sorted(f[:-5] for f in os.listdir(C.VEHICLE_DIR) if f.endswith(".yaml"))
        raise FileNotFoundError(f"vehicle: {vehicle!r}: not a file and not a shipped vehicle "
                                f"({', '.join(shipped)})")
    return C.load_vehicle(path)


class Sample(dict):
    """One instant: channel name -> float (``UNITS`` gives the units); ``.obs`` the driver's view."""

    __slots__ = ("obs",)


def sample_from_outputs(o, command):
    """A :class:`Sample` from ``Simulator.outputs()`` (or the same dict built from messages)
    and the command held up to it (``drive`` records the one held from it on).
    Accelerations are horizontal, in the heading frame (ISO 8855: parallel to the road
    plane)."""
    yaw = o["yaw"]
    c, s = math.cos(yaw), math.sin(yaw)
    a = o["acceleration_inertial"]
    v = o["velocity_body"]
    w = o["angular_velocity_body"]
    p = o["position"]
    smp = Sample(t=o["t"], x=p[0], y=p[1], yaw=yaw, roll=o["roll"], pitch=o["pitch"], vx=v[0], vy=v[1],
                 speed=o["speed"], yaw_rate=w[2], ax=c * a[0] + s * a[1], ay=-s * a[0] + c * a[1],
                 sideslip=math.atan2(v[1], max(abs(v[0]), 1e-6)),
                 swa=command.steering_wheel_angle, throttle=command.throttle, brake=command.brake,
                 gear=float(o["gear"]), engine_speed=o["engine_speed"])
    for key in STEERING_TORQUE_KEYS:
        if key in o:
            smp["steering_torque"] = float(o[key])
            break
    for wh, keys in zip(o["wheels"], _WHEEL_SAMPLE_KEYS):
        for key, ok in keys:
            smp[key] = float(wh[ok])
    smp.obs = observation(o["t"], p, o["orientation_xyzw"], v, w, o["engine_speed"], o["gear"])
    return smp


class InProcess:
    """The car simulated in this process (``Simulator``), commands held for ``period`` s."""

    def __init__(self, vehicle, *, dt=1e-3, period=0.01, integrator="rk4", aero=True, terrain=None):
        self.vehicle = resolve_vehicle(vehicle)
        self.sim = Simulator(self.vehicle, dt=dt, integrator=integrator, aero=aero, terrain=terrain)
        self.n = int(round(period / dt))
        if self.n < 1 or abs(self.n * dt - period) > 1e-9:
            raise ValueError(f"period {period!r} s: must be a whole number of steps of dt = {dt!r} s")
        self.period = self.n * dt
        self.command = Command()
        #: the road's friction coefficient where no patch says otherwise (the tyre law's mu)
        self.road_friction = float(self.sim.model.terrain[terrain_mod.T_MU])

    @property
    def t(self):
        return self.sim.t

    def reset(self, speed=0.0, gear=0, x=0.0, y=0.0, yaw=0.0):
        self.sim.reset(x=x, y=y, yaw=yaw, speed=speed, gear=gear)
        self.command = Command(gear=int(gear))
        return self.sample()

    def step(self, command):
        self.command = command
        self.sim.set_command(SimCommand(command.throttle, command.brake, command.clutch, int(command.gear),
                                        command.steering_wheel_angle))
        self.sim.step(self.n)
        return self.sample()

    def sample(self):
        return sample_from_outputs(self.sim.outputs(), self.command)

    def snapshot(self):
        s = self.sim
        return (s.x.copy(), s.t, s.steps, s.model.disc.copy(), self.command)

    def restore(self, snap):
        x, t, steps, disc, cmd = snap
        s = self.sim
        s.set_state(x.copy(), t, disc.copy())
        s.steps = steps
        self.command = cmd
        s.set_command(SimCommand(cmd.throttle, cmd.brake, cmd.clutch, int(cmd.gear), cmd.steering_wheel_angle))
        return self.sample()


def default_backend(vehicle, backend=None):
    """``backend`` is a factory ``f(vehicle) -> backend`` (default :class:`InProcess`)."""
    return (backend or InProcess)(vehicle)


class Recorder:
    """Collects samples into channels (name -> array) for a Result."""

    def __init__(self):
        self.rows = []

    def __call__(self, sample, **extra):
        row = dict(sample)
        row.update(extra)
        self.rows.append(row)
        return sample

    def __len__(self):
        return len(self.rows)

    def array(self, name):
        return np.array([r.get(name, np.nan) for r in self.rows], float)

    def channels(self, names, extra_units=None):
        units = dict(UNITS, **(extra_units or {}))
        return {n: (units.get(n, ""), self.array(n)) for n in names}


#: the channels of a sample that are the command, not the car's state
COMMAND_CHANNELS = ("swa", "throttle", "brake")


def drive(backend, controller, duration, record=None, stop=None, record_first=False):
    """Run ``controller(sample) -> Command`` for ``duration`` s (or until ``stop(sample)``).

    Returns the last sample. ``record(sample)`` sees every sample after the first (and
    the first with ``record_first``), each once the command applied from it on is known:
    a sample's command channels (``COMMAND_CHANNELS``) are the command held from its
    instant to the next sample's, so that the input is the right-continuous zero-order
    hold it is (its value at t_k is the one the car gets from t_k on; a step of the
    input shows at the sample it starts from, not one period later). The last sample,
    with no command after it, keeps the one held up to it. ``stop`` sees each sample as
    soon as it is stepped to.
    """
    smp = backend.sample()
    n = int(round(duration / backend.period))
    task = None
    if getattr(backend, "external_controller", False):
        task = getattr(controller, "task", None)
        if task is None:
            raise OpenLoopError("this procedure's input is prescribed (a steer or pedal program, no path to "
                                "follow): a user's controller cannot drive it; run it with --ros (its own "
                                f"driver through the ROS graph). Procedures a controller drives: "
                                f"{', '.join(TASK_PROCEDURES)}")
        backend.plan(task, duration)
    held = smp if record_first else None        # a sample waiting for the command applied from it on
    for _ in range(n):
        nxt = backend.step_task(task, smp) if task is not None else backend.step(controller(smp))
        if held is not None and record is not None:
            for k in COMMAND_CHANNELS:          # nxt carries the command held over [smp, nxt)
                held[k] = nxt[k]
            record(held)
        smp = held = nxt
        if stop is not None and stop(smp):
            break
    if held is not None and record is not None:
        record(held)
    return smp


@dataclass
class Task:
    """What a path-following driver of a procedure is asked to do: follow ``path`` (a
    :class:`vehicle_sim.drivers.Path`, odom frame) at ``speed`` (m/s) in ``gear`` (0: the
    driver's choice); pedals released while ``pedals_released(sample)`` (None: never)."""

    path: object
    speed: float
    gear: int = 0
    pedals_released: object = None

    def released(self, sample):
        return bool(self.pedals_released is not None and self.pedals_released(sample))


#: the procedures a user's controller can drive (their drivers carry a Task)
TASK_PROCEDURES = ("iso4138", "iso3888_2")


class OpenLoopError(ValueError):
    """A user's controller was asked to drive a procedure whose input is prescribed."""


def driver_controller(driver):
    """A ``controller(sample)`` from a :class:`vehicle_sim.drivers.Driver` (``update(obs)``)."""
    return lambda smp: driver.update(smp.obs)


class Progress:
    """Reports ``fraction`` done (0..1) and a short text to ``callback`` (or nothing)."""

    def __init__(self, callback=None, total=1.0):
        self.callback, self.total, self.done = callback, float(total), 0.0

    def __call__(self, text="", advance=0.0):
        self.done = min(self.total, self.done + advance)
        if self.callback is not None:
            self.callback(self.done / self.total if self.total else 1.0, text)
