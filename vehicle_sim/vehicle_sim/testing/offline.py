"""Offline runs: a scenario's driver against the ROS-free Simulator (no DDS, no
processes)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class Trace:
    """Time series of an offline run (lists, one entry per control period)."""

    t: list = field(default_factory=list)
    x: list = field(default_factory=list)
    y: list = field(default_factory=list)
    yaw: list = field(default_factory=list)
    speed: list = field(default_factory=list)
    lateral_acceleration: list = field(default_factory=list)
    yaw_rate: list = field(default_factory=list)
    engine_speed: list = field(default_factory=list)
    gear: list = field(default_factory=list)
    commands: list = field(default_factory=list)
    path_error: list = field(default_factory=list)   # CG lateral error to the driver's path (m)

    def after(self, t0):
        """Indices with t >= t0."""
        return [i for i, t in enumerate(self.t) if t >= t0]


def readout_observation(sim, t_ns, v):
    """The driver's Observation at ``t_ns`` from ``v = sim.readout()`` (the values of
    Simulator.outputs() without building its dict): the same observation (and time
    arithmetic) as driver_nodes.driver_node makes from odometry."""
    from ..core import readout as RO
    from ..drivers import observation

    return observation(t_ns / 1e9, v[RO.O_POSITION:RO.O_POSITION + 3], v[RO.O_ORIENTATION:RO.O_ORIENTATION + 4],
                       v[RO.O_VELOCITY_BODY:RO.O_VELOCITY_BODY + 3],
                       v[RO.O_ANGULAR_VELOCITY_BODY:RO.O_ANGULAR_VELOCITY_BODY + 3], v[RO.O_ENGINE_SPEED],
                       sim.command.gear)


def run_offline(scenario, duration=None, control_rate=None, driver=None, simulator=None,
                on_step=None):
    """Run a scenario's driver against ``vehicle_sim.simulator.Simulator`` without ROS,
    through the simulation session the simulator node steps in lockstep
    (``vehicle_sim.sim.session``): each control period the driver sees the state (as the
    ROS driver node would, from odometry and powertrain state) and its command answers the
    period (an invalid one is rejected and the held command stays, as in the node; the
    scenario's command watchdog applies). Returns a :class:`Trace` (one entry per
    control period). ``scenario``: path, name or Scenario; ``on_step(sim, obs, command)``
    is called at each control instant, before the period is stepped."""
    from ..config import scenario as S
    from ..core import readout as RO
    from ..sim.session import Initial, SafeCommand, Session, SessionConfig
    from ..sim.simulator import Command, Simulator

    sc = scenario if isinstance(scenario, S.Scenario) else S.load(scenario)
    dt_ns = int(round(1e9 / sc.physics_rate))
    sim = simulator or Simulator(sc.vehicle, terrain=sc.terrain(), dt=1.0 / sc.physics_rate,
                                 integrator=sc.integrator)
    drv = driver if driver is not None else sc.make_driver()
    if drv is None:
        raise ValueError(f"{sc.path}: scenario has no driver")
    drv.reset()
    rate = control_rate or sc.control_rate
    T = duration if duration is not None else (sc.duration or 10.0)
    periods = int(round(T * rate))
    steps_per_period = int(round(sc.physics_rate / rate))
    # nothing is published: the publish instants are the control instants
    cfg = SessionConfig(physics_rate=sc.physics_rate, publish_rate=rate, control_rate=rate, mode="lockstep",
                        command_timeout=sc.command_timeout, safe_command=SafeCommand.from_dict(sc.safe_command),
                        on_model_error="raise", command_max_age=sc.command_max_age)
    i = sc.initial
    session = Session(sim, cfg, Initial(i.x, i.y, i.yaw, i.speed, i.gear))
    session.duration_ns = periods * steps_per_period * dt_ns
    tr = Trace()
    steering = getattr(drv, "steering", None)

    def answer(s):
        # the values Simulator.outputs() holds, read from its flat vector (the dict costs
        # as much again as the readout)
        v = sim.readout()
        obs = readout_observation(sim, s.t_ns, v)
        c = drv.update(obs)
        s.receive(Command(**c.as_dict()), s.t_ns)
        tr.t.append(sim.t)
        tr.x.append(obs.x)
        tr.y.append(obs.y)
        tr.yaw.append(obs.yaw)
        tr.speed.append(obs.speed)
        tr.lateral_acceleration.append(v[RO.O_LATERAL_ACCELERATION])
        tr.yaw_rate.append(obs.yaw_rate)
        tr.engine_speed.append(obs.engine_speed)
        tr.gear.append(obs.gear)
        tr.commands.append(c)
        tr.path_error.append(steering.cg_error(obs) if steering is not None else math.nan)
        if on_step is not None:
            on_step(sim, obs, c)

    if periods > 0:
        session.run(answer)
    return tr
