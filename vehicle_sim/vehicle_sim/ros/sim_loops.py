"""The simulator node's three pacing loops around its session (``self.session``):
when to step, never how (the instants, command rules and watchdog are the session's).

``realtime``  absolute deadlines: step k is due at ``wall0 + (k - k0) dt / real_time_factor``;
              a late wake-up runs every due step at once (catch-up, one ``advance``);
              more than ``max_catch_up`` behind: the lag is dropped (an overrun).
              Publishing is deferred (``sim_publish``): the messages of an instant are
              sent by a thread without the GIL (``publish_thread``), or else from the
              loop in the slack before the next deadline, none started later than
              ``PUMP_MARGIN`` periods before it.
``fast``      one publish period per ``advance``, ROS callbacks in between.
``lockstep``  the period's state is published; the period is advanced once the session
              is answered (a command stamped t_k) or ``~/step`` is called; the partial
              state is re-sent every ``lockstep_resend`` wall s while waiting, and after
              ``lockstep_timeout`` (if > 0; a dynamic parameter) the period advances with
              the held command (the watchdog's safe command once ``command_timeout`` passed).

At the end of a run (:meth:`PacingLoops.flush_acks`) the node waits until its reliable
readers have acknowledged the last messages: an exiting writer takes undelivered ones
with it. In lockstep and fast nothing paces the run but the simulator (and its
controller), so a reader outside the loop, a recorder starved by a loaded machine, can
be far behind when the run ends: there the wait is ``EXIT_ACK_TIMEOUT`` s (an
acknowledgement can wait for the writer's next heartbeat, 3 s in Fast DDS), and the
history the reader catches up from is deep (``qos_depth``: sim_params). Topics whose
readers had not acknowledged are the summary's ``unacknowledged_topics``.
"""

from __future__ import annotations

import gc
import json
import time

from . import util as rosutil

NS_PER_S = 1_000_000_000
#: commands taken at most in one service of the callbacks (the rest: at the next one)
DRAIN_MAX = 200
#: realtime: no deferred message is started later than this many physics periods before
#: the next deadline (sending one takes ~0.02-0.2 ms here; a tick is late after one period)
PUMP_MARGIN = 0.3
#: lockstep and fast: wall s the node waits at exit for its readers (see above)
EXIT_ACK_TIMEOUT = 10.0
#: realtime: the same (the wall clock paces the run: readers keep up)
EXIT_ACK_TIMEOUT_REALTIME = 1.0
#: wall s of one wait for acknowledgements (a second signal is handled between two)
ACK_SLICE = 0.1


class PacingLoops:
    """Mixin of SimNode: needs ``session``, ``cfg``, ``p``, ``context``, ``executor``,
    ``publishers``, ``diagnostics``, ``log``, ``real_time_factor``, ``resume_gate``, ``resume()``,
    ``mode`` (its ~/pause and ~/step services are here)."""

    # ------------------------------------------------------------------ services
    # (~/pause and ~/step are the same for one vehicle and a fleet; ~/reset and ~/resume
    # differ: a fleet resets all its vehicles, a single simulator has a resume gate)
    def _srv_pause(self, request, response):
        self.session.paused = True
        response.success, response.message = True, f"paused at t={self.session.t_ns / NS_PER_S:.6f} s"
        return response

    def _srv_step(self, request, response):
        if self.mode != "lockstep" and not self.session.paused:
            response.success, response.message = False, "~/step works in lockstep mode or while paused"
            return response
        self._step_request = True
        response.success = True
        response.message = f"stepping one control period from t={self.session.t_ns / NS_PER_S:.6f} s"
        return response

    def init_pacing(self):
        self.loop_stats = {"late_ticks": 0, "late_episodes": 0, "ticks": 0, "overruns": 0, "dropped_time": 0.0,
                           "lockstep_resends": 0, "lockstep_timeouts": 0}
        self.max_lateness = 0.0
        self.lockstep_times = None
        self._step_request = False
        self._hold_sent = 0.0
        self._run_wall, self._run_wall_since = 0.0, None
        self._rebase = True
        self._state_sent_wall = self._period_wall = None
        self.unacknowledged_topics = set()
        self.end_hooks = getattr(self, "end_hooks", [])    # called once the loop has ended (finish_run)

    # ------------------------------------------------------------------ wall time
    def _account_wall(self, now, running=True):
        """Accumulate wall time spent running (not paused) for the total real-time factor."""
        if self._run_wall_since is not None:
            self._run_wall += now - self._run_wall_since
        self._run_wall_since = now if running else None

    def run_wall(self, now=None):
        """Wall time spent running: accounted so far, or up to ``now``."""
        if now is None or self._run_wall_since is None:
            return self._run_wall
        return self._run_wall + (now - self._run_wall_since)

    def _spin(self, timeout):
        """Service ROS callbacks: wait up to ``timeout`` for one, then take every command
        already queued behind it (an executor runs one callback per spin: at one spin per
        physics step a burst would otherwise outgrow the queue before it is counted)."""
        cn = self.session.counters
        n = cn.received
        rosutil.spin_once(self.executor, self.context, timeout)
        s = self.session
        for _ in range(DRAIN_MAX):
            if cn.received == n or s.answered:     # (lockstep: answered, step now; the rest next time)
                return
            n = cn.received
            rosutil.spin_once(self.executor, self.context, 0.0)

    def _diag_due(self, now):
        self.diagnostics.due(now)

    def all_publishers(self):
        """The Publishers of every vehicle this loop steps (a fleet overrides it)."""
        return [self.publishers]

    def _work_s(self):
        """A function: (s in Simulator.step, s publishing) so far, over every vehicle."""
        sessions = getattr(self.session, "sessions", None) or [self.session]
        pubs = self.all_publishers()
        if len(sessions) == 1 and len(pubs) == 1:
            s, p = sessions[0], pubs[0]
            return lambda: (s.counters.physics_s, p.publish_s)
        return lambda: (sum(s.counters.physics_s for s in sessions), sum(p.publish_s for p in pubs))

    def _set_deferred(self, on):
        """Deferred publishing on or off (with a sender thread when ``publish_thread``);
        off sends what is queued first and stops the thread."""
        for p in self.all_publishers():
            if on and not p.deferred and self.p.get("publish_thread", True):
                p.start_sender()
            if not on:
                p.flush()
                p.stop_sender()
            p.deferred = on

    def _pump(self, until):
        """Send deferred messages until ``until`` (monotonic s); True when all are sent."""
        done = True
        for p in self.all_publishers():
            if p.pending:
                done = p.pump(until) and done
        return done

    # ------------------------------------------------------------------ acknowledgements
    def _await_acks(self, timeout):
        """Wait (``timeout`` wall s in all) until the reliable readers of every topic have
        acknowledged what was published; the topics still unacknowledged."""
        from rclpy.duration import Duration

        end = time.monotonic() + timeout
        late = []
        for pub in self.acked_publishers():
            while True:
                # in slices: the wait is one blocking C call, and a second signal's Python
                # handler runs only once it returns
                left = max(0.0, end - time.monotonic())
                try:
                    ok = pub.wait_for_all_acked(Duration(nanoseconds=int(min(left, ACK_SLICE) * NS_PER_S)))
                except Exception:  # noqa: BLE001 - a publisher being torn down: nothing to wait for
                    ok = True
                if ok or left <= ACK_SLICE:
                    break
            if not ok:
                late.append(pub.topic_name)
        return late

    def acked_publishers(self):
        """The writers whose readers the end of a run waits for: the state topics', the
        translated commands' (command_interfaces.py) and the components' (ros/container.py:
        their last messages, a composed driver's commands, are the run's too)."""
        pubs = [pub for p in self.all_publishers() for pub in p.pub.values()]
        for owner in getattr(self, "units", None) or [self]:         # (a fleet: its vehicles)
            ci = getattr(owner, "command_interface", None)
            if ci is not None:
                pubs.append(ci.cmd_pub)
        return pubs + list(getattr(self, "extra_acked_publishers", ()))

    def end_run(self, graceful, before=None):
        """What ``run`` does once its loop has ended (``before``: the node's own closing,
        first): the wall time, the stop's signal (``stopped_by``), :meth:`finish_run`, then,
        with signals ignored from now on, the summary line. A second signal before the
        summary only cuts the rest short."""
        try:
            if before is not None:
                before()
            self._account_wall(time.monotonic())
            self.stopped_by = graceful.name
            if graceful.signal is not None:
                self.log.info(f"{graceful.name}: stopped at t={self.session.t_ns / NS_PER_S:.6f} s")
            self.finish_run(graceful)
        except KeyboardInterrupt:
            graceful.forced = True
        graceful.disarm()
        print("vehicle_sim summary: " + json.dumps(self.summary()), flush=True)

    def finish_run(self, graceful):
        """The end of a run, with the context alive: the last diagnostics, then the wait for
        the readers (:meth:`flush_acks`), left out after a second signal (``graceful``:
        util.GracefulStop), which also cuts a wait short."""
        if not self.context.ok() or graceful.forced:
            return
        try:
            for hook in self.end_hooks:      # (ros/container.py: its components' last callbacks)
                try:
                    hook()
                except Exception as e:  # noqa: BLE001 - reported; the run's end goes on
                    self.log.error(f"at the end of the run: {type(e).__name__}: {e}")
            self._last_diagnostics()
            self.flush_acks()
        except KeyboardInterrupt:
            self.log.warning(f"second {graceful.name}: exiting without waiting for the readers")

    def _last_diagnostics(self):
        try:
            self.diagnostics.publish()
        except Exception as e:  # noqa: BLE001 - a publisher being torn down; reported
            self.log.warning(f"the last diagnostics were not published: {type(e).__name__}: {e}")

    def flush_acks(self):
        """At the end of a run: wait until reliable readers acknowledged the last messages
        (the parameter ``exit_ack_timeout`` s; automatic: ``EXIT_ACK_TIMEOUT`` s in lockstep
        and fast, ``EXIT_ACK_TIMEOUT_REALTIME`` s in realtime), so that a recorder has the
        final states."""
        if not self.context.ok():
            return
        timeout = float(self.p.get("exit_ack_timeout") or 0.0) or (
            EXIT_ACK_TIMEOUT_REALTIME if self.mode == "realtime" else EXIT_ACK_TIMEOUT)
        late = self._await_acks(timeout)
        if late:
            self.unacknowledged_topics.update(late)
            self.log.warning(f"at exit, the reliable readers of {', '.join(late)} had not acknowledged the last "
                             f"messages within {timeout:g} s: they may lack the run's final states")

    # ------------------------------------------------------------------ loops
    def run_loop(self):
        s = self.session
        if not s.paused:
            s.publish(full=True)
        loop = {"realtime": self._loop_realtime, "fast": self._loop_fast, "lockstep": self._loop_lockstep}
        # Everything allocated so far (modules, numba, rclpy) is permanent: keep the
        # garbage collector's full collections short during the loop.
        gc.collect()
        gc.freeze()
        loop[self.cfg.mode]()

    def _hold(self):
        """Paused, or waiting for the first command: service callbacks, keep diagnostics.
        While waiting for the first command the state at t = 0 is re-sent periodically
        (event-driven controllers answer states)."""
        s = self.session
        now = time.monotonic()
        self._account_wall(now, running=False)
        self._diag_due(now)
        if s.paused and self.resume_gate.pending_since is not None and self.resume_gate.ready():
            self.resume()                # a ~/resume waiting for its subscribers (sim_resume.py)
        if not s.paused:
            if s.published_k is None:
                s.publish(full=True)
                self._hold_sent = now
            elif now - self._hold_sent > self.cfg.lockstep_resend:
                s.publish(full=False)
                self._hold_sent = now
        self._spin(0.02)
        if self._step_request:           # one control period while paused
            self._step_request = False
            s.advance(s.steps_per_ctl)
        self._rebase = True

    def _waiting_for_first_command(self):
        s = self.session
        return self.p["wait_for_command"] and not s.got_command and s.k == 0

    def _loop_realtime(self):
        try:
            self._realtime_steps()
        finally:
            self._set_deferred(False)

    def _realtime_steps(self):
        s, st, ctx = self.session, self.loop_stats, self.context
        max_catch_up = self.cfg.max_catch_up
        dt_wall = s.dt / self.real_time_factor
        was_late = False
        while not s.stopped and ctx.ok():
            if s.paused or self._waiting_for_first_command():
                self._set_deferred(False)
                self._hold()
                continue
            self._set_deferred(True)
            now = time.monotonic()
            if self._rebase:
                if s.published_k is None:
                    s.publish(full=True)
                    now = time.monotonic()
                dt_wall = s.dt / self.real_time_factor
                wall0, k0 = now, s.k
                self._account_wall(now)
                self._rebase = False
            due = k0 + int((now - wall0) / dt_wall)
            behind = due - s.k
            if behind > 0:
                # lateness of the oldest due step: its deadline is wall0 + (k + 1 - k0) dt
                lateness = now - (wall0 + (s.k + 1 - k0) * dt_wall)
                if lateness > self.max_lateness:
                    self.max_lateness = lateness
                # steps due more than one period ago are late
                late = min(behind, max(0, int((now - wall0) / dt_wall - 1.0) + k0 - s.k))
                st["late_ticks"] += late
                # one stall makes several ticks late at once: an episode is a run of late
                # steps after an on-time one (the count rare stalls are compared by)
                if late and not was_late:
                    st["late_episodes"] += 1
                was_late = late > 0
                st["ticks"] += behind
                if behind * dt_wall > max_catch_up:
                    # too far behind to catch up: drop the time, keep stepping from now
                    st["overruns"] += 1
                    st["dropped_time"] += (behind - 1) * s.dt
                    wall0, k0 = now - dt_wall, s.k
                    behind = 1
                s.advance(behind)
            self._diag_due(now)
            nxt = wall0 + (s.k + 1 - k0) * dt_wall
            self._pump(nxt - PUMP_MARGIN * dt_wall)
            self._spin(nxt - time.monotonic())

    def _loop_fast(self):
        s, ctx = self.session, self.context
        while not s.stopped and ctx.ok():
            if s.paused or self._waiting_for_first_command():
                self._hold()
                continue
            if self._rebase:
                if s.published_k is None:
                    s.publish(full=True)
                self._account_wall(time.monotonic())
                self._rebase = False
            s.advance(s.steps_per_pub - s.k % s.steps_per_pub)
            self._spin(0.0)
            self._diag_due(time.monotonic())

    def _loop_lockstep(self):
        s, st, ctx = self.session, self.loop_stats, self.context
        resend = self.cfg.lockstep_resend
        self._state_sent_wall = None
        perf = time.perf_counter
        lt = self.lockstep_times = {"wait": 0.0, "advance": 0.0, "periods": 0, "physics": 0.0, "publish": 0.0}
        work_s = self._work_s()
        while not s.stopped and ctx.ok():
            if s.paused:
                self._hold()
                self._state_sent_wall = None
                continue
            now = time.monotonic()
            if self._rebase:
                self._account_wall(now)
                self._rebase = False
            if self._state_sent_wall is None:      # (re)publish the state of this period
                if s.k and s.k % s.steps_per_pub:
                    s.publish(full=False)
                elif s.published_k != s.k:
                    s.publish(full=True)
                self._state_sent_wall = self._period_wall = now
                t_wait = perf()
            if s.answered or self._step_request:
                t0 = perf()
                lt["wait"] += t0 - t_wait
                self._step_request = False
                st["ticks"] += 1
                ph0, pu0 = work_s()
                s.advance_period()                 # publishes the next period's state
                t_wait = perf()
                lt["advance"] += t_wait - t0
                ph1, pu1 = work_s()
                lt["physics"] += ph1 - ph0
                lt["publish"] += pu1 - pu0
                lt["periods"] += 1
                self._state_sent_wall = self._period_wall = time.monotonic()
                if self.diagnostics.next_due <= self._state_sent_wall:
                    self._diag_due(self._state_sent_wall)
                continue
            timeout = self.cfg.lockstep_timeout          # dynamic (vsim launch --on-driver-exit safe sets it)
            if timeout and now - self._period_wall > timeout:
                st["lockstep_timeouts"] += 1
                self.log.warning(f"no command stamped t={s.t_ns / NS_PER_S:.6f} s within "
                                 f"{timeout:g} s: advancing with the held command",
                                 throttle_duration_sec=5.0)
                self._step_request = True
                continue
            if now - self._state_sent_wall > resend:
                st["lockstep_resends"] += 1
                s.publish(full=False)
                self._state_sent_wall = now
            if self.diagnostics.next_due <= now:
                self._diag_due(now)
            wait = min(0.05, resend)
            if timeout:
                wait = min(wait, max(0.0, self._period_wall + timeout - now))
            self._spin(wait)
