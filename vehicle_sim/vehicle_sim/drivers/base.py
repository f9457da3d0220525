"""What a driver sees and what it commands, and the driver interface.

A driver is an object with

    reset()                      back to its initial internal state
    update(obs) -> Command       the command for the observation ``obs``

where ``obs`` is an :class:`Observation` (time, planar pose, forward speed, yaw rate,
engine speed, engaged gear) and :class:`Command` carries the five DriverCommand fields.
Conventions: SI units, REP 103 (x forward, y left, yaw counter-clockwise), steering-wheel
angle positive to the left.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

TWO_PI = 2.0 * math.pi


class DriverConfigError(ValueError):
    """A driver specification is invalid; the message names the field and the value."""


def direction_sign(v, where):
    """+1 for 'left', -1 for 'right' (anything else is an error naming ``where``)."""
    if v not in ("left", "right"):
        raise DriverConfigError(f"{where}: {v!r}: expected left | right")
    return 1.0 if v == "left" else -1.0


@dataclass
class Command:
    """The five fields of vehicle_sim_msgs/DriverCommand."""

    throttle: float = 0.0
    brake: float = 0.0
    clutch: float = 0.0
    gear: int = 0
    steering_wheel_angle: float = 0.0

    def as_dict(self) -> dict:
        # (dataclasses.asdict copies recursively: 10 us, a tenth of an offline control period)
        return {"throttle": self.throttle, "brake": self.brake, "clutch": self.clutch, "gear": self.gear,
                "steering_wheel_angle": self.steering_wheel_angle}


@dataclass
class Observation:
    """What a driver sees of the car (odom frame, REP 103)."""

    t: float                    # s, simulation time
    x: float                    # m, CG position in odom
    y: float
    yaw: float                  # rad
    speed: float                # m/s, forward (body x) velocity
    yaw_rate: float = 0.0       # rad/s
    engine_speed: float = 0.0   # rad/s
    gear: int = 0               # engaged gear (-1, 0, 1..n)
    lateral_speed: float = 0.0  # m/s, body y velocity


def heading_from_quaternion(x, y, z, w):
    """Heading (rad) of the body x axis projected on the ground, from the orientation
    quaternion (x, y, z, w) of base_link in odom: atan2(R[1,0], R[0,0])."""
    return math.atan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z))


def observation(t, position, orientation_xyzw, velocity_body, angular_velocity_body,
                engine_speed=0.0, gear=0):
    """An Observation from the quantities published on odom / powertrain_state (the
    same arithmetic in the ROS driver node and in offline runs)."""
    q = orientation_xyzw
    return Observation(t, float(position[0]), float(position[1]), heading_from_quaternion(*q),
                       float(velocity_body[0]), float(angular_velocity_body[2]), float(engine_speed),
                       int(gear), float(velocity_body[1]))


def clamp(v, lo, hi):
    return lo if v < lo else hi if v > hi else v


def wrap_angle(a):
    """a wrapped to (-pi, pi]."""
    a = math.fmod(a + math.pi, TWO_PI)
    if a <= 0.0:
        a += TWO_PI
    return a - math.pi


class Driver:
    """Base: ``reset()`` and ``update(obs) -> Command``; ``needs_powertrain`` tells the ROS
    wrapper whether it must wait for the PowertrainState of each period."""

    needs_powertrain = False

    def reset(self):
        pass

    def update(self, obs: Observation) -> Command:  # pragma: no cover - interface
        raise NotImplementedError
