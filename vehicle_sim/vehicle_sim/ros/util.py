"""Small rclpy helpers shared by the project's nodes (simulator, driver, recorder, player)."""
from __future__ import annotations

import signal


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


#: s a node's teardown may take before its process exits anyway (see shutdown_node)
TEARDOWN_TIMEOUT = 5.0


def shutdown_node(executor, node, exit_code=0, timeout=TEARDOWN_TIMEOUT):
    """Tear a node down at exit, ignoring further Ctrl-C / SIGTERM meanwhile (a clean
    exit matters more than a second signal), then shut rclpy down.

    Bounded: the node's work is done and flushed when this is called, and what remains
    (the executor, the node's and the middleware's threads, the interpreter's exit) once
    hung for more than 10 s after a SIGTERM that came during start-up, on a machine with
    two CPU hogs (twice in about 200 stops: the launcher then had to SIGKILL it). If the
    process has not exited ``timeout`` s from now, the Python stacks of all its threads
    go to stderr and it exits at once with ``exit_code`` (what the node's run returned)."""
    import os
    import sys
    import threading

    import rclpy

    def guard():
        import faulthandler
        import time

        time.sleep(timeout)
        sys.stderr.write(f"[{os.path.basename(sys.argv[0] or 'node')}] teardown still running after {timeout:g} s: "
                         f"exiting with code {exit_code}; the threads' stacks:\n")
        faulthandler.dump_traceback(all_threads=True)
        sys.stderr.flush()
        os._exit(exit_code)

    threading.Thread(target=guard, name="teardown-guard", daemon=True).start()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if node is not None:
        try:
            executor.shutdown(timeout_sec=2.0)
        except Exception:  # noqa: BLE001 - shutting down anyway
            pass
        node.destroy_node()
    rclpy.try_shutdown()
