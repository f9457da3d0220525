"""A sweep's run in the ROS graph is measured from its recording: a recording with a hole
or without its end must be a run error naming what is missing, never metrics (a final
position 10 m short once came out of a recording that had lost its last 0.47 s)."""

from types import SimpleNamespace

import numpy as np
import pytest

from vehicle_sim.ros.sweep_graph import IncompleteRecordingError, check_complete


def run(duration=1.5, physics=1000.0, publish=100.0, control=100.0):
    return SimpleNamespace(duration=duration, physics_rate=physics, publish_rate=publish, control_rate=control)


def test_a_whole_run_passes():
    check_complete("/v/odom", np.arange(150, dtype=np.int64) * 10_000_000, run())     # 0 .. 1.49 s


def test_a_lost_tail_names_the_count_and_the_missing_span():
    with pytest.raises(IncompleteRecordingError, match=r"/v/odom has 103 of the 150 messages of the run "
                                                       r"\(47 missing, the first at 1\.030 s, the last at 1\.490 s\)"):
        check_complete("/v/odom", np.arange(103, dtype=np.int64) * 10_000_000, run())


def test_a_hole_and_a_late_start_are_errors():
    stamps = np.delete(np.arange(150, dtype=np.int64) * 10_000_000, 70)
    with pytest.raises(IncompleteRecordingError, match=r"149 of the 150 .*1 missing, at 0\.700 s"):
        check_complete("/v/odom", stamps, run())
    with pytest.raises(IncompleteRecordingError, match=r"147 of the 150 .*the first at 0\.000 s, the last at 0\.020 s"):
        check_complete("/v/odom", np.arange(3, 150, dtype=np.int64) * 10_000_000, run())


def test_out_of_order_with_nothing_missing_is_an_error():
    stamps = np.arange(150, dtype=np.int64) * 10_000_000
    stamps[[10, 11]] = stamps[[11, 10]]
    with pytest.raises(IncompleteRecordingError, match="none missing, but out of order or repeated"):
        check_complete("/v/odom", stamps, run())


def test_publish_and_control_instants_both_count():
    # odometry is published at both: 40 Hz publish (25 ms) and 100 Hz control (10 ms) in 0.2 s
    # give 0, 10, 20, 25, 30, 40, 50, ... 190 ms
    want = np.union1d(np.arange(0, 195, 25), np.arange(0, 195, 10)) * 1_000_000
    check_complete("/v/odom", want, run(duration=0.2, publish=40.0))
    with pytest.raises(IncompleteRecordingError, match="1 missing, at 0.025 s"):
        check_complete("/v/odom", want[want != 25_000_000], run(duration=0.2, publish=40.0))
