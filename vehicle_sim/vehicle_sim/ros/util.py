"""Small rclpy helpers shared by the project's nodes (simulator, driver, recorder, player)."""
from __future__ import annotations

import signal
import time

#: s a service request waits for its answer before it is sent again (PendingCall)
CALL_RESEND = 2.0


def spin_once(executor, context, timeout):
    """``executor.spin_once`` that reports a signal-driven shutdown as such.

    When rclpy's SIGINT/SIGTERM handler shuts the context down while the wait
    set is waiting, rclpy raises a bare RuntimeError from its C++ layer
    instead of ExternalShutdownException. With the context down that is a
    clean stop: it is re-raised as ExternalShutdownException; any other
    RuntimeError propagates.
    """
    from rclpy.executors import ExternalShutdownException
    try:
        executor.spin_once(timeout_sec=max(0.0, timeout))
    except RuntimeError:
        if context.ok():
            raise
        raise ExternalShutdownException() from None


class PendingCall:
    """A service request that is sent again while no answer comes; the first answer to
    any of its sends counts.

    Why: a client whose ``service_is_ready()`` is true reaches the server with its
    requests, but the server's reply writer may not have matched the client's reply
    reader yet, and Fast DDS drops a reply it cannot deliver within 0.1 s ("failed to
    send response (timeout)"; seen on a loaded CI machine, where the launcher then
    waited for a ~/resume answer that never came). So a service called through this must
    take a repeated request as a no-op (~/resume, set_parameters with the same values,
    list_parameters and get_parameters do).

    ``make_request()`` builds each send's request. The caller waits as it likes (a
    blocking loop, a timer) and calls ``send()`` when ``overdue()``."""

    def __init__(self, client, make_request, resend=None):
        self.client, self.make_request = client, make_request
        self.resend = CALL_RESEND if resend is None else resend   # s
        self.futures = []
        self.send()

    @property
    def sends(self):
        """How many times the request was sent."""
        return len(self.futures)

    def send(self):
        self.futures.append(self.client.call_async(self.make_request()))
        self.sent = time.monotonic()

    def done(self):
        return any(f.done() for f in self.futures)

    def result(self):
        """The first answer (``done()`` must be true)."""
        return next(f.result() for f in self.futures if f.done())

    def overdue(self):
        """No answer yet, and ``resend`` s since the last send."""
        return not self.done() and time.monotonic() - self.sent >= self.resend

    def poll(self):
        """``done()``, after sending again if overdue: the predicate of a caller that
        spins until the answer comes (the test harness's ``wait_for``)."""
        if self.overdue():
            self.send()
        return self.done()


def stopped_during_start_up(name, context=None):
    """True, after saying so on stderr, if a node's construction failed because a
    SIGINT/SIGTERM shut its context down meanwhile (rclpy's signal handler does, and the
    next rclpy call raises "context is invalid"): the launcher's stop during start-up,
    a clean exit (code 0), not an error with a traceback. False otherwise: the caller
    re-raises."""
    import sys

    import rclpy

    if (context if context is not None else rclpy.get_default_context()).ok():
        return False
    print(f"{name}: stopped by a signal during start-up", file=sys.stderr)
    return True


class GracefulStop:
    """SIGINT and SIGTERM as a request to end a run cleanly, for a node whose loop checks
    a stop flag (the simulator's: every period, at most ``sim_loops``' longest wait, 50 ms,
    apart, or one period in realtime when that is longer).

    rclpy's own handler shuts the context down on the spot, so the node could neither
    publish its last diagnostics nor wait for its readers to acknowledge what it sent: a
    recorder behind it (lockstep and fast runs are paced by nothing but the simulator)
    lost the messages not yet taken. Here, once the node is built and :meth:`attach`-ed,
    the first signal calls ``target.stop()`` (the run ends at the next period, and the
    node's exit path runs in full with the context alive); a second one raises
    KeyboardInterrupt: the exit goes on without the wait (which waits in short slices, so
    that it is cut short). Before the node is attached there is nothing to finish: a signal
    raises KeyboardInterrupt at once (``run_node_main``: a clean stop during start-up).
    :meth:`disarm` once the run's end is done: signals are ignored from then on (the
    teardown is bounded by ``shutdown_node``). :meth:`install` before
    ``rclpy.init(signal_handler_options=SignalHandlerOptions.NO)``."""

    def __init__(self):
        self.signal = None              # the first signal's number (once attached)
        self.forced = False             # a second signal came
        self.target = None
        self.installed = False

    def install(self):
        signal.signal(signal.SIGINT, self._on_signal)
        signal.signal(signal.SIGTERM, self._on_signal)
        self.installed = True
        return self

    def attach(self, target):
        self.target = target

    def disarm(self):
        if self.installed:              # (a node run in-process leaves the caller's handlers be)
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)

    @property
    def name(self):
        return None if self.signal is None else signal.Signals(self.signal).name

    def _on_signal(self, sig, frame):
        if self.target is None:
            raise KeyboardInterrupt
        if self.signal is None:
            self.signal = sig
            try:
                self.target.stop()
            except Exception:  # noqa: BLE001 - a stop that fails: stop the hard way
                self.forced = True
                raise KeyboardInterrupt from None
            return
        self.forced = True
        raise KeyboardInterrupt


#: s a node's teardown may take before its process exits anyway (see shutdown_node)
TEARDOWN_TIMEOUT = 5.0

#: s after the guard's message before the last-resort exit timer fires
_TIMER_MARGIN = 1.0
#: s by which the libc timer's message precedes its exit (_arm_exit_timer)
_MESSAGE_LEAD = 0.5


#: the exit timers' message buffers, alive until the process ends
_TIMER_MESSAGES = []


def _arm_exit_timer(seconds, exit_code, message):
    """Arm POSIX timers whose expiry calls libc's ``perror(message)`` and, ``_MESSAGE_LEAD``
    s later, ``_exit(exit_code)``, each on a thread of libc's own (SIGEV_THREAD). Unlike a Python
    thread they need neither the GIL nor a live interpreter, so they also end a teardown
    that hangs in C++ while holding the GIL, or after the interpreter's finalization has
    begun. Returns False where no such timer can be made (not Linux/glibc): the Python
    guard alone then bounds the exit."""
    import ctypes

    class Timespec(ctypes.Structure):
        _fields_ = [("tv_sec", ctypes.c_long), ("tv_nsec", ctypes.c_long)]

    class Itimerspec(ctypes.Structure):
        _fields_ = [("it_interval", Timespec), ("it_value", Timespec)]

    class Sigevent(ctypes.Structure):        # glibc's struct sigevent (64 bytes)
        _fields_ = [("sigev_value", ctypes.c_void_p), ("sigev_signo", ctypes.c_int),
                    ("sigev_notify", ctypes.c_int), ("sigev_notify_function", ctypes.c_void_p),
                    ("sigev_notify_attributes", ctypes.c_void_p), ("_pad", ctypes.c_int * 8)]

    SIGEV_THREAD, CLOCK_MONOTONIC = 2, 1
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        text = ctypes.create_string_buffer(message.encode())
        _TIMER_MESSAGES.append(text)

        def arm(at, function, argument):
            event = Sigevent(sigev_value=argument, sigev_notify=SIGEV_THREAD,
                             sigev_notify_function=ctypes.cast(function, ctypes.c_void_p).value)
            timer = ctypes.c_void_p()
            if libc.timer_create(CLOCK_MONOTONIC, ctypes.byref(event), ctypes.byref(timer)) != 0:
                return False
            whole = int(at)
            when = Itimerspec(Timespec(0, 0), Timespec(whole, int((at - whole) * 1e9)))
            return libc.timer_settime(timer, 0, ctypes.byref(when), None) == 0

        # two threads that the kernel may start in either order: the message goes first by
        # a margin (50 ms was not enough under two CPU hogs: the exit came first, silently)
        return (arm(max(0.001, seconds - _MESSAGE_LEAD), libc.perror, ctypes.addressof(text))
                and arm(seconds, libc._exit, int(exit_code) & 0xFF))
    except (AttributeError, OSError, ValueError):
        return False


def bound_exit(exit_code=0, timeout=TEARDOWN_TIMEOUT):
    """From now on the process exits within about ``timeout`` s, with ``exit_code``, even
    if what is left of it (the middleware's teardown, the interpreter's exit) hangs: call
    it once the process's work is done and flushed (see shutdown_node)."""
    import faulthandler
    import os
    import sys
    import threading

    who = f"[{os.path.basename(sys.argv[0] or 'node')}]"
    guard_at = timeout + 0.1                 # after faulthandler's stacks

    def guard():
        import time

        time.sleep(guard_at)
        sys.stderr.write(f"{who} teardown still running after {timeout:g} s: "
                         f"exiting with code {exit_code} (the threads' stacks above)\n")
        sys.stderr.flush()
        os._exit(exit_code)

    try:
        sys.stderr.flush()
        faulthandler.dump_traceback_later(timeout, exit=False, file=sys.stderr)
    except (AttributeError, OSError, ValueError, RuntimeError):
        pass                                 # no real file behind stderr: no stacks
    last = guard_at + _TIMER_MARGIN
    _arm_exit_timer(last, exit_code, f"{who} teardown still running after {last - _MESSAGE_LEAD:g} s, beyond the "
                                     f"interpreter's reach: exiting with code {exit_code} in {_MESSAGE_LEAD:g} s "
                                     f"(libc's last error)")
    threading.Thread(target=guard, name="teardown-guard", daemon=True).start()


def shutdown_node(executor, node, exit_code=0, timeout=TEARDOWN_TIMEOUT):
    """Tear a node down at exit, ignoring further Ctrl-C / SIGTERM meanwhile (a clean
    exit matters more than a second signal), then shut rclpy down.

    Bounded: the node's work is done and flushed when this is called, and what remains
    (the executor, the node's and the middleware's threads, the interpreter's exit) once
    hung for more than 10 s after a SIGTERM that came during start-up, on a machine with
    two CPU hogs (a few times in some hundreds of stops: the launcher then had to SIGKILL
    it). Through :func:`bound_exit`: if the process has not exited ``timeout`` s from
    now, the Python stacks of all its threads go to stderr (faulthandler's watchdog,
    which needs no GIL), a line says so, and the process exits with ``exit_code`` (what
    the node's run returned): from a Python thread if the interpreter can still run one,
    else ``_TIMER_MARGIN`` s later from a libc timer (a hang that holds the GIL, as the
    12-17 CI run's sim did: its Python guard never ran)."""
    import rclpy

    bound_exit(exit_code, timeout)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if node is not None:
        try:
            executor.shutdown(timeout_sec=2.0)
        except Exception:  # noqa: BLE001 - shutting down anyway
            pass
        node.destroy_node()
    rclpy.try_shutdown()


def run_node_main(name, build, config_errors, run, teardown=None):
    """A node process's main after ``rclpy.init``: ``build()`` the node, ``run(node)``
    (its exit code), then :func:`shutdown_node` of ``node.executor`` and ``node.node``
    with that code (``teardown(node)`` first, when given). A configuration error
    (``config_errors``) is reported and exits 2; a signal during construction
    (:func:`stopped_during_start_up`) and Ctrl-C exit 0."""
    import sys

    node, code = None, 0
    try:
        try:
            node = build()
        except config_errors as e:
            print(f"{name}: configuration error: {e}", file=sys.stderr)
            code = 2
            return code
        except Exception:
            if stopped_during_start_up(name):
                return 0
            raise
        try:
            code = run(node)
        except Exception:
            code = 1                 # (the exit bound's code, should the teardown hang)
            raise
        return code
    except KeyboardInterrupt:
        if node is None:
            print(f"{name}: stopped by a signal during start-up", file=sys.stderr, flush=True)
        return 0
    finally:
        if node is not None and teardown is not None:
            teardown(node)
        shutdown_node(node.executor if node else None, node.node if node else None, code)
