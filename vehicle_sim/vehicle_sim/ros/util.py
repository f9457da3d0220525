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


def shutdown_node(executor, node):
    """Tear a node down at exit, ignoring further Ctrl-C / SIGTERM meanwhile (a clean
    exit matters more than a second signal), then shut rclpy down."""
    import rclpy
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if node is not None:
        try:
            # bounded: the exit must not hang on an executor whose spin a signal interrupted
            # (a driver once ignored SIGTERM for 10 s in the launcher test; not reproduced)
            executor.shutdown(timeout_sec=2.0)
        except Exception:  # noqa: BLE001 - shutting down anyway
            pass
        node.destroy_node()
    rclpy.try_shutdown()
