"""vehicle_sim.sim.streams: the stamps the simulator publishes on each state stream, and
the check of a recording's streams against them (`vsim bag info`), on a shipped
recording and on copies of it with messages taken out."""

from pathlib import Path

import numpy as np
import pytest
from vehicle_sim.bag import BagReader
from vehicle_sim.bag.format import NS
from vehicle_sim.bag.reader import scan
from vehicle_sim.bag.writer import BagWriter
from vehicle_sim.sim import streams as ST

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "bags" / "paper_turn_double_wishbone.mcap"
MS = 1_000_000


def test_publish_instants_and_in_lockstep_the_control_instants_of_the_partial_streams():
    r = ST.RunRates(1000.0, 40.0, 100.0, lockstep=True)
    both = np.union1d(np.arange(0, 201, 25), np.arange(0, 201, 10)) * MS
    assert np.array_equal(ST.expected_stamps(r, "odom", 0, 200 * MS), both)               # partial
    assert np.array_equal(ST.expected_stamps(r, "tire_states", 0, 200 * MS), np.arange(0, 201, 25) * MS)
    realtime = ST.RunRates(1000.0, 40.0, 100.0, lockstep=False)
    assert np.array_equal(ST.expected_stamps(realtime, "odom", 0, 200 * MS), np.arange(0, 201, 25) * MS)
    # a window not on the grid starts at the next instant
    assert ST.expected_stamps(r, "tire_states", 3 * MS, 60 * MS).tolist() == [25 * MS, 50 * MS]


def test_stream_keys_of_recorded_topics():
    assert ST.stream_key("/vehicle/odom") == "odom" and ST.stream_key("/tf") == "tf"
    assert ST.stream_key("/clock") == "clock" and ST.stream_key("/car2/tire_states") == "tire_states"
    assert ST.stream_key("/vehicle/command") is None and ST.stream_key("/tf_static") is None


def test_check_stamps_counts_holes_resends_and_stamps_off_the_grid():
    r = ST.RunRates(1000.0, 100.0, 100.0, lockstep=True)
    s = np.arange(0, 1001, 10) * MS
    ok = ST.check_stamps("/v/odom", "odom", np.concatenate([s, s[:5]]), r)           # re-sends repeat stamps
    assert ok.complete and ok.expected == ok.recorded == 101 and ok.covers_run(ST.RunRates(1000, 100, 100, True, 1.0))
    holed = ST.check_stamps("/v/odom", "odom", np.delete(s, [40, 41, 42]), r)
    assert not holed.complete and holed.missing.tolist() == [400 * MS, 410 * MS, 420 * MS]
    assert holed.describe() == "/v/odom: 3 of 101 missing (the first at 0.400 s, the last at 0.420 s)"
    off = ST.check_stamps("/v/odom", "odom", np.append(s, 1005 * MS), r)
    assert not off.complete and off.unexpected == 1 and "1 stamped off the run's instants" in off.describe()
    late = ST.check_stamps("/v/odom", "odom", s[10:], r)                  # joined late: no gap, not the run
    assert late.complete and not late.covers_run(ST.RunRates(1000, 100, 100, True, 1.0))


def _copy_without(src, dst, topic, drop):
    """A copy of the recording ``src`` without the messages of ``topic`` whose index is in ``drop``."""
    s = scan(src)
    with BagWriter(dst) as w:
        for name, meta in s.metadata:
            if name != "rosbag2":
                w.add_metadata(name, meta)
        names = {}
        for cid, ch in sorted(s.channels.items()):
            sch = s.schemas[ch.schema_id]
            names[cid] = w.add_topic(ch.topic, sch.name, msgdef=sch.data.decode()).name
        allm = []
        for cid, cd in s.messages.items():
            allm += [(lt, cid, i, d) for i, (lt, d) in enumerate(zip(cd.log_time, cd.data))
                     if not (s.channels[cid].topic == topic and i in drop)]
        for lt, cid, _, d in sorted(allm, key=lambda m: m[0]):
            w.write(names[cid], bytes(d), lt)


def test_vsim_bag_info_says_a_recording_holds_every_message_or_which_are_missing(tmp_path, capsys):
    from vehicle_sim.tools import bag as tool

    assert tool.main(["info", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    assert "Streams:           every message the simulator published" in out
    assert "/vehicle/odom: all 3601 messages" in out and "not the whole run" not in out

    holed = tmp_path / "holed.mcap"
    _copy_without(EXAMPLE, holed, "/vehicle/tire_states", set(range(1000, 1047)))
    assert tool.main(["info", str(holed)]) == 0
    out = capsys.readouterr().out
    assert "NOT every message" in out
    assert "/vehicle/tire_states: 47 of 3601 missing (the first at 10.000 s, the last at 10.460 s)" in out
    assert "/vehicle/odom: all 3601 messages" in out
    from vehicle_sim.tools.paper import read           # the paper's report refuses it, naming the hole
    with pytest.raises(ValueError, match=r"tire_states: 47 of 3601 missing .*the report would be wrong"):
        read(holed)

    empty = tmp_path / "empty.mcap"                             # a recorder stopped before the run began
    _copy_without(EXAMPLE, empty, "/vehicle/odom", set(range(3601)))
    assert tool.main(["info", str(empty)]) == 0
    out = capsys.readouterr().out
    assert "NOT every message" in out and "  /vehicle/odom: no messages" in out

    cut = tmp_path / "cut.mcap"                                   # the last 0.47 s lost: no hole, not the run
    _copy_without(EXAMPLE, cut, "/vehicle/odom", set(range(3554, 3601)))
    rep = ST.stream_report(BagReader(cut), "/vehicle/odom")
    assert rep.complete and rep.last_ns == 35_530_000_000 and not rep.covers_run(ST.run_rates(BagReader(cut)))
    assert tool.main(["info", str(cut)]) == 0
    assert "/vehicle/odom: all 3554 messages (not the whole run)" in capsys.readouterr().out


def test_rates_come_from_the_simulator_node_or_the_session_config():
    rates = ST.run_rates(BagReader(EXAMPLE))                    # an in-process session's recording
    assert rates == ST.RunRates(1000.0, 100.0, 100.0, True, 36.0)
    assert rates.duration * NS == 36 * NS


def test_without_rates_the_streams_are_not_checked(tmp_path, capsys):
    from vehicle_sim.tools import bag as tool

    p = tmp_path / "bare.mcap"
    with BagWriter(p) as w:
        w.add_topic("/vehicle/odom", "nav_msgs/msg/Odometry")
    assert tool.main(["info", str(p)]) == 0
    assert "Streams:           not checked (no simulator rates in the metadata)" in capsys.readouterr().out


def test_a_launcher_checks_a_file_without_rates_with_its_scenarios(tmp_path):
    """A recorder stopped before it fetched the simulator's parameters leaves no rates in
    the file, and one stopped before any message no topic: `vsim launch` checks it with
    the scenario's rates and topics (stream_info's fallback and topics)."""
    from vehicle_sim.tools.bag import stream_info

    p = tmp_path / "bare.mcap"
    with BagWriter(p) as w:
        w.add_topic("/vehicle/odom", "nav_msgs/msg/Odometry")
    assert stream_info(p)["rates"] is None
    assert stream_info(p, fallback=ST.RunRates(1000.0, 100.0, 100.0, True, 5.0))["streams"] == []
    # (a file without a message of a topic has no record of it: the launcher names its topics)
    d = stream_info(p, fallback=ST.RunRates(1000.0, 100.0, 100.0, True, 5.0), topics=["/vehicle/odom", "/x"])
    assert d["rates_from"] == "fallback"
    assert [x["summary"] for x in d["streams"]] == ["/vehicle/odom: no messages"]


def test_a_run_stopped_before_its_first_state_has_nothing_missing(tmp_path):
    """Ctrl-C to `vsim launch` while the simulator still waits to resume (its summary:
    publishes 0) leaves a recording without messages, which is complete: nothing was
    published. With one state published the same file lacks messages."""
    import io
    import json
    import signal
    from types import SimpleNamespace

    from vehicle_sim.tools.launcher import Launcher

    p = tmp_path / "stopped.mcap"
    with BagWriter(p) as w:
        w.add_metadata("vehicle_sim.sim_node", {"parameters": json.dumps(
            {"physics_rate": 1000.0, "publish_rate": 100.0, "control_rate": 100.0, "mode": "lockstep"})})
        w.add_topic("/vehicle/odom", "nav_msgs/msg/Odometry")
    topics = ["/vehicle/odom", "/clock"]
    for publishes, complete in ((0, True), (1, False)):
        out = io.StringIO()
        launcher = Launcher(SimpleNamespace(), out=out)
        launcher._signal = signal.SIGINT
        launcher.nodes = [SimpleNamespace(name="sim", summary={"publishes": publishes, "sim_time": 0.0}),
                          SimpleNamespace(name="recorder", recorded=str(p), summary=None)]
        assert launcher.check_recording(topics=topics) is complete, out.getvalue()
        said = out.getvalue()
        if complete:
            assert "no messages; the simulator published none before it stopped" in said
        else:
            assert "lacks messages the simulator published" in said and "/vehicle/odom: no messages" in said
