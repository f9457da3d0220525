"""The simulator node's diagnostics (``<ns>/diagnostics``, two statuses: simulation and
command; keys in docs/ros_api.md) and the summary printed at exit."""

from __future__ import annotations

import time

NS_PER_S = 1_000_000_000


def _stamp(t_ns):
    return t_ns // NS_PER_S, t_ns % NS_PER_S


class Diagnostics:
    """Diagnostics of ``sim`` (a SimNode): real-time factor over the last window, counters."""

    def __init__(self, sim):
        self.sim = sim
        self.start(time.monotonic())

    def start(self, now):
        self._wall, self._t_ns, self._rejected = now, 0, 0
        self.next_due = now
        self.last_rtf_window = 0.0

    def due(self, now):
        """Publish if a diagnostics period has passed (``diagnostics_rate`` of wall time)."""
        if now >= self.next_due:
            self.next_due = max(self.next_due + 1.0 / self.sim.cfg.diagnostics_rate, now)
            self.publish()

    def _simulation_status(self, now, DiagnosticStatus, KeyValue):
        node, s, st = self.sim, self.sim.session, self.sim.loop_stats
        cfg = node.cfg
        sim_s = s.t_ns / NS_PER_S
        simulated_ns = s.counters.simulated_ns
        run_wall = node.run_wall(now)
        win_wall = now - self._wall
        rtf_window = ((s.t_ns - self._t_ns) / NS_PER_S) / win_wall if win_wall > 0 else 0.0
        rtf_total = (simulated_ns / NS_PER_S) / run_wall if run_wall > 0 else 0.0
        self._wall, self._t_ns = now, s.t_ns
        self.last_rtf_window = rtf_window
        late_frac = st["late_ticks"] / st["ticks"] if st["ticks"] else 0.0
        OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
        b = lambda v: "true" if v else "false"  # noqa: E731

        d = DiagnosticStatus(name=f"{node.node.get_name()}: simulation", hardware_id=node.vehicle_name)
        d.level, d.message = OK, f"{cfg.mode}, t = {sim_s:.3f} s"
        if s.paused:
            d.message += ", paused"
        if s.model_error:
            d.level, d.message = ERROR, f"model error: {s.model_error}"
        elif cfg.mode == "realtime" and st["ticks"] > 1000 and (late_frac > 0.01 or st["overruns"]):
            d.level, d.message = WARN, f"not keeping real time: {late_frac:.2%} late ticks, {st['overruns']} overruns"
        d.values = [KeyValue(key=k, value=v) for k, v in (
            ("mode", cfg.mode), ("sim_time", f"{sim_s:.6f}"), ("paused", b(s.paused)),
            ("real_time_factor", f"{rtf_window:.4f}"), ("real_time_factor_total", f"{rtf_total:.5f}"),
            ("target_real_time_factor", f"{node.real_time_factor:g}" if cfg.mode == "realtime" else "none"),
            ("physics_steps", str(simulated_ns // s.dt_ns)), ("ticks", str(st["ticks"])),
            ("late_ticks", str(st["late_ticks"])), ("late_episodes", str(st["late_episodes"])),
            ("late_tick_fraction", f"{late_frac:.6f}"),
            ("max_lateness_ms", f"{node.max_lateness * 1e3:.3f}"),
            ("overruns", str(st["overruns"])), ("dropped_time", f"{st['dropped_time']:.6f}"),
            ("physics_rate", f"{cfg.physics_rate:g}"), ("publish_rate", f"{cfg.publish_rate:g}"),
            ("control_rate", f"{cfg.control_rate:g}"), ("integrator", cfg.integrator),
            ("lockstep_resends", str(st["lockstep_resends"])),
            ("fast_serialization", b(all(node.publishers.fast_cdr.values()))))]
        return d

    def _command_status(self, DiagnosticStatus, KeyValue):
        node, s = self.sim, self.sim.session
        cn = s.counters
        b = lambda v: "true" if v else "false"  # noqa: E731
        d = DiagnosticStatus(name=f"{node.node.get_name()}: command", hardware_id=node.vehicle_name)
        age = s.command_age_ns / NS_PER_S
        timeout = s.command_timeout_ns / NS_PER_S
        c = s.sim.command
        if s.watchdog_active:
            d.level = DiagnosticStatus.WARN
            d.message = f"no command for {age:.3f} s (timeout {timeout:g} s): safe command active"
        elif cn.rejected > self._rejected:
            d.level = DiagnosticStatus.WARN
            d.message = f"rejected commands: {cn.last_rejection}"
        else:
            d.level, d.message = DiagnosticStatus.OK, "ok" if s.got_command else "no command received yet"
        self._rejected = cn.rejected
        d.values = [KeyValue(key=k, value=v) for k, v in (
            ("command_age", f"{age:.6f}"), ("command_timeout", f"{timeout:g}"),
            ("watchdog_active", b(s.watchdog_active)), ("watchdog_engagements", str(cn.watchdog_engagements)),
            ("commands_received", str(cn.received)), ("commands_rejected", str(cn.rejected)),
            ("commands_stale", str(cn.stale)),
            ("rejected_fields", ", ".join(f"{k}={v}" for k, v in sorted(cn.rejected_by_field.items()))),
            ("last_rejection", cn.last_rejection),
            ("applied_throttle", f"{c.throttle:g}"), ("applied_brake", f"{c.brake:g}"),
            ("applied_clutch", f"{c.clutch:g}"), ("applied_gear", str(c.gear)),
            ("applied_steering_wheel_angle", f"{c.steering_wheel_angle:g}"))]
        for k in sorted(cn.rejected_by_field):
            d.values.append(KeyValue(key=f"rejected.{k}", value=str(cn.rejected_by_field[k])))
        return d

    def publish(self):
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

        from .sim_publish import serialize

        now = time.monotonic()
        arr = DiagnosticArray(status=[self._simulation_status(now, DiagnosticStatus, KeyValue),
                                      self._command_status(DiagnosticStatus, KeyValue)])
        ci = getattr(self.sim, "command_interface", None)
        if ci is not None:
            arr.status.append(ci.diagnostic_status(DiagnosticStatus, KeyValue, self.sim.node.get_name(),
                                                   self.sim.vehicle_name))
        t_ns = self.sim.session.t_ns
        arr.header.stamp.sec, arr.header.stamp.nanosec = _stamp(t_ns)
        self.sim.publishers.emit("diagnostics", serialize(arr), t_ns)


def summary(sim):
    """Figures of the run so far (also printed as a JSON line at exit)."""
    s, st = sim.session, sim.loop_stats
    cn = s.counters
    cfg = sim.cfg
    wall = sim.run_wall()
    sim_s = cn.simulated_ns / NS_PER_S
    lt = sim.lockstep_times
    return {"mode": cfg.mode, "sim_time": s.t_ns / NS_PER_S, "simulated": sim_s, "wall": wall,
            "stopped_by": getattr(sim, "stopped_by", None),
            "real_time_factor": sim_s / wall if wall > 0 else None,
            "ticks": st["ticks"], "late_ticks": st["late_ticks"], "late_episodes": st["late_episodes"],
            "late_tick_fraction": st["late_ticks"] / st["ticks"] if st["ticks"] else 0.0,
            "max_lateness_ms": sim.max_lateness * 1e3, "overruns": st["overruns"],
            "dropped_time": st["dropped_time"], "publishes": cn.publishes,
            "commands_received": cn.received, "commands_rejected": cn.rejected,
            "rejected_fields": dict(cn.rejected_by_field), "commands_stale": cn.stale,
            "watchdog_engagements": cn.watchdog_engagements, "lockstep_resends": st["lockstep_resends"],
            "model_errors": cn.model_errors,
            "unacknowledged_topics": sorted(getattr(sim, "unacknowledged_topics", ())), "physics_rate": cfg.physics_rate,
            "publish_rate": cfg.publish_rate, "control_rate": cfg.control_rate,
            "physics_wall_s": cn.physics_s, "publish_wall_s": sim.publishers.publish_s,
            "publish_ms_mean": 1e3 * sim.publishers.publish_s / max(1, cn.publishes),
            "send_max_ms": 1e3 * sim.publishers.send_max_s, "sends_over_1ms": sim.publishers.slow_sends,
            **(sim.command_interface.stats() if getattr(sim, "command_interface", None) is not None else {}),
            **({"lockstep_wait_ms": 1e3 * lt["wait"] / max(1, lt["periods"]),
                "lockstep_advance_ms": 1e3 * lt["advance"] / max(1, lt["periods"]),
                "lockstep_physics_ms": 1e3 * lt["physics"] / max(1, lt["periods"]),
                "lockstep_publish_ms": 1e3 * lt["publish"] / max(1, lt["periods"])} if lt else {})}
