"""The recorder (vehicle_sim.recorder) and bag tools (vehicle_sim.bag, vsim bag): files that
rosbags and Rerun open, stamps as log times, QoS matching, no loss in a burst, clean
finish on SIGTERM, recovery after SIGKILL, metadata, and re-simulation to zero deviation."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

NS = 1_000_000_000
REPO = Path(__file__).resolve().parents[2]


# ----------------------------------------------------------------------------- helpers

def start_recorder(env, out, *args, cwd=None):
    argv = [sys.executable, "-m", "vehicle_sim.recorder", "-o", str(out), "--sim-node", "none", *map(str, args)]
    return subprocess.Popen(argv, env=env, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def stop(proc, sig=signal.SIGTERM, timeout=30):
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
        raise AssertionError(f"process did not stop within {timeout} s:\n{out}")
    return out


def rosbags_read(path):
    """{topic: [(log_time, msgtype, message)]} read by rosbags' AnyReader."""
    from rosbags.highlevel import AnyReader

    out = {}
    with AnyReader([Path(path)]) as r:
        types = {c.topic: c.msgtype for c in r.connections}
        for conn, ts, raw in r.messages():
            out.setdefault(conn.topic, []).append((ts, conn.msgtype, r.deserialize(raw, conn.msgtype)))
        for t in types:
            out.setdefault(t, [])
    return out


def rerun_convert(path, tmp_path):
    """Rerun's own MCAP importer (`rerun mcap convert`: no viewer, no server)."""
    import shutil

    exe = shutil.which("rerun")
    assert exe, "the rerun CLI (rerun-sdk) is not installed"
    out = tmp_path / (Path(path).stem + "_import.rrd")
    p = subprocess.run([exe, "mcap", "convert", str(path), "-o", str(out), "--application-id", "vsim_test"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    assert out.stat().st_size > 0
    return out


def has_summary(path):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return summary is not None and summary.statistics is not None


def stamp_of(msg):
    h = msg.header if hasattr(msg, "header") else msg.transforms[0].header if hasattr(msg, "transforms") else None
    st = h.stamp if h is not None else msg.clock
    return st.sec * NS + st.nanosec


class Publishers:
    """In-process publishers of the test: Odometry, DriverCommand, Clock, a transient-local
    /tf_static and an unstamped std_msgs/String, all reliable with a deep history."""

    def __init__(self, context, ns="/t", depth=20000):
        import rclpy
        from nav_msgs.msg import Odometry
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import String
        from tf2_msgs.msg import TFMessage
        from vehicle_sim_msgs.msg import DriverCommand

        self.node = rclpy.create_node("test_publishers", context=context)
        rel = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        tl = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.types = {f"{ns}/odom": Odometry, f"{ns}/command": DriverCommand, "/clock": Clock, f"{ns}/note": String}
        self.pub = {t: self.node.create_publisher(c, t, rel) for t, c in self.types.items()}
        self.pub["/tf_static"] = self.node.create_publisher(TFMessage, "/tf_static", tl)
        self.ns = ns

    def message(self, topic, k, t_ns):
        from rclpy.serialization import serialize_message

        m = self.types[topic]()
        if topic.endswith("odom"):
            m.pose.pose.position.x = float(k)
            m.header.frame_id = "odom"
        elif topic.endswith("command"):
            m.throttle, m.gear = 0.5, 2
        elif topic == "/clock":
            m.clock.sec, m.clock.nanosec = t_ns // NS, t_ns % NS
            return serialize_message(m)
        else:
            m.data = f"note {k}"
            return serialize_message(m)
        m.header.stamp.sec, m.header.stamp.nanosec = t_ns // NS, t_ns % NS
        return serialize_message(m)

    def publish_tf_static(self):
        from geometry_msgs.msg import TransformStamped
        from tf2_msgs.msg import TFMessage

        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "base_link", "imu_link"
        t.transform.rotation.w = 1.0
        self.pub["/tf_static"].publish(TFMessage(transforms=[t]))

    def matched(self, topics):
        return all(self.pub[t].get_subscription_count() >= 1 for t in topics)

    def close(self):
        self.node.destroy_node()


# ------------------------------------------------------------------------------- tests

@pytest.mark.timeout(120)
def test_burst_without_loss_then_sigterm_leaves_a_complete_file(rclpy_context, ros_env, tmp_path, wait_until):
    """Five topics, 4000 messages each published as fast as Python can: every one is in
    the file, with log_time = publish_time = the stamp; transient-local /tf_static is
    caught although published before the recorder started; an unstamped type gets the
    /clock time; SIGTERM finishes the file (summary); rosbags, `bag info` and Rerun agree."""
    N = 4000
    pubs = Publishers(rclpy_context)
    pubs.publish_tf_static()
    out, stats = tmp_path / "burst.mcap", tmp_path / "stats.json"
    meta_file = tmp_path / "meta.yaml"
    meta_file.write_text("operator: test\nrun: {n: 4000}\n")
    text_file = tmp_path / "vehicle.txt"
    text_file.write_text("vehicle text\nline 2\n")
    rec = start_recorder(ros_env, out, "--namespace", "/t", "odom", "command", "note", "/clock", "/tf_static",
                         "--stats", stats, "--wait-topics", "0", "--poll", "0.2",
                         "--metadata", "scenario_name=burst", "--metadata", f"vehicle_yaml=@{text_file}",
                         "--metadata-file", meta_file, cwd=tmp_path)
    try:
        data_topics = ["/t/odom", "/t/command", "/clock"]
        everything = data_topics + ["/t/note", "/tf_static"]
        assert wait_until(lambda: pubs.matched(everything) or rec.poll() is not None, 30), "the recorder never subscribed"
        assert rec.poll() is None, rec.communicate()[0]
        # the burst: pre-serialized bytes, stamps k ms
        payload = {t: [pubs.message(t, k, k * 1_000_000) for k in range(N)] for t in data_topics}
        for k in range(N):
            for t in data_topics:
                pubs.pub[t].publish(payload[t][k])
        last_clock = (N - 1) * 1_000_000
        for t in data_topics:
            assert pubs.pub[t].wait_for_all_acked(), f"{t}: not acknowledged"
        time.sleep(0.3)     # the clock has been handled before the unstamped notes arrive
        for k in range(10):
            pubs.pub["/t/note"].publish(pubs.message("/t/note", k, 0))
        assert pubs.pub["/t/note"].wait_for_all_acked()
        time.sleep(0.5)     # the recorder's executor hands the acknowledged samples to the writer
        log = stop(rec, signal.SIGTERM)
    finally:
        if rec.poll() is None:
            rec.kill()
        pubs.close()
    assert rec.returncode == 0, log
    assert has_summary(out), "no summary after SIGTERM"
    counts = json.loads(stats.read_text())["counts"]
    assert counts == {"/t/odom": N, "/t/command": N, "/clock": N, "/t/note": 10, "/tf_static": 1}, log

    got = rosbags_read(out)
    for t in data_topics:
        msgs = got[t]
        assert len(msgs) == N, f"{t}: {len(msgs)} of {N} in the file"
        assert [ts for ts, _, _ in msgs] == [k * 1_000_000 for k in range(N)], f"{t}: log times are not the stamps"
        assert all(stamp_of(m) == ts for ts, _, m in msgs)
    assert [m.pose.pose.position.x for _, _, m in got["/t/odom"]] == [float(k) for k in range(N)]
    assert got["/t/command"][0][1] == "vehicle_sim_msgs/msg/DriverCommand"
    assert len(got["/tf_static"]) == 1 and got["/tf_static"][0][2].transforms[0].child_frame_id == "imu_link"
    assert [ts for ts, _, _ in got["/t/note"]] == [last_clock] * 10, "unstamped type: log time = last /clock"

    from vehicle_sim.bag import BagReader, info

    r = BagReader(out)
    ch_qos = r.topics["/tf_static"].qos[0]
    assert (ch_qos["reliability"], ch_qos["durability"]) == ("reliable", "transient_local")
    assert r.topics["/t/odom"].type_hash.startswith("RIHS01_")
    meta = r.metadata("vehicle_sim")
    assert meta["scenario_name"] == "burst" and meta["vehicle_yaml"] == "vehicle text\nline 2\n"
    assert meta["operator"] == "test" and json.loads(meta["run"]) == {"n": 4000}
    assert len(meta["physics_hash"]) == 16 and meta["version"]
    import yaml

    bag = yaml.safe_load(r.metadata("rosbag2")["serialized_metadata"])
    assert bag["version"] == 9 and bag["storage_identifier"] == "mcap" and bag["message_count"] == 3 * N + 11
    d = info(out)
    assert d["complete"] and {x["name"]: x["count"] for x in d["topics"]} == counts
    assert abs(next(x for x in d["topics"] if x["name"] == "/t/odom")["rate_hz"] - 1000.0) < 1e-6
    p = subprocess.run([sys.executable, "-m", "vehicle_sim.tools.bag", "info", str(out)], capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 0 and "/t/odom" in p.stdout and "Complete:          yes" in p.stdout, p.stdout + p.stderr
    rerun_convert(out, tmp_path)


@pytest.mark.timeout(120)
def test_sigkill_then_recover_keeps_every_complete_chunk(rclpy_context, ros_env, tmp_path, wait_until):
    """A recorder killed with SIGKILL leaves a file without summary; `vsim bag recover`
    rebuilds one holding every message of every complete chunk (counted independently
    with the mcap package's stream reader) plus the metadata; rosbags and Rerun open it."""
    from mcap.stream_reader import StreamReader
    from mcap.records import Message

    pubs = Publishers(rclpy_context)
    out = tmp_path / "killed.mcap"
    rec = start_recorder(ros_env, out, "--namespace", "/t", "odom", "command", "/clock",
                         "--chunk-interval", "0.2", "--wait-topics", "0", "--poll", "0.2",
                         "--metadata", "scenario_name=killed", cwd=tmp_path)
    stop_flag = threading.Event()
    try:
        topics = ["/t/odom", "/t/command", "/clock"]
        assert wait_until(lambda: pubs.matched(topics) or rec.poll() is not None, 30), "never subscribed"

        def stream():
            k = 0
            while not stop_flag.is_set():
                for t in topics:
                    pubs.pub[t].publish(pubs.message(t, k, k * 2_000_000))
                k += 1
                time.sleep(0.002)
        th = threading.Thread(target=stream, daemon=True)
        th.start()
        time.sleep(2.5)
        rec.send_signal(signal.SIGKILL)
        rec.communicate(timeout=30)
        stop_flag.set()
        th.join(5)
    finally:
        stop_flag.set()
        if rec.poll() is None:
            rec.kill()
        pubs.close()
    assert rec.returncode == -signal.SIGKILL
    from vehicle_sim.bag import scan

    assert not scan(out).complete, "a killed writer cannot have finished the file"

    # independent count: messages of the chunks the mcap package can read before the damage
    expected = {}
    with open(out, "rb") as f:
        try:
            for rec_ in StreamReader(f, validate_crcs=True).records:
                if isinstance(rec_, Message):
                    expected[rec_.channel_id] = expected.get(rec_.channel_id, 0) + 1
        except Exception:  # noqa: BLE001 - the truncated tail
            pass
    assert sum(expected.values()) > 100, f"too little was written before the kill: {expected}"

    fixed = tmp_path / "fixed.mcap"
    p = subprocess.run([sys.executable, "-m", "vehicle_sim.cli", "bag", "recover", str(out), "-o", str(fixed)],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stdout + p.stderr
    assert has_summary(fixed)
    got = rosbags_read(fixed)
    assert sum(len(v) for v in got.values()) == sum(expected.values())
    from vehicle_sim.bag import BagReader

    s = scan(out)
    names = {cid: ch.topic for cid, ch in s.channels.items()}
    assert {names[c]: n for c, n in expected.items()} == {t: len(v) for t, v in got.items() if v}
    for t, msgs in got.items():
        ts = [x[0] for x in msgs]
        assert ts == sorted(ts) and all(stamp_of(m) == x for x, _, m in msgs)
    r = BagReader(fixed)
    assert r.complete and r.metadata("vehicle_sim")["scenario_name"] == "killed"
    rerun_convert(fixed, tmp_path)


@pytest.mark.timeout(60)
def test_offline_recording_is_a_rosbag2_file_and_resimulates_to_zero(tmp_path):
    """The example writer (ROS-free Simulator in lockstep, rclpy serialization): rosbags
    reads every topic with the expected types, counts and 10 ms stamps; re-simulation
    from the metadata alone reports exactly zero deviation on every stream."""
    from vehicle_sim.tools.examples import make_recording
    from vehicle_sim.tools.resim import resim

    out = tmp_path / "dlc.mcap"
    make_recording(out, "paper_double_wishbone", {"type": "double_lane_change", "speed": 16.7, "gear": 3},
                   {"speed": 16.7, "gear": 3}, 2.0)
    got = rosbags_read(out)
    types = {"/vehicle/odom": "nav_msgs/msg/Odometry", "/vehicle/tire_states": "vehicle_sim_msgs/msg/TireStates",
             "/vehicle/suspension_state": "vehicle_sim_msgs/msg/SuspensionState",
             "/vehicle/powertrain_state": "vehicle_sim_msgs/msg/PowertrainState",
             "/vehicle/imu": "sensor_msgs/msg/Imu", "/vehicle/joint_states": "sensor_msgs/msg/JointState",
             "/vehicle/pose": "geometry_msgs/msg/PoseStamped", "/tf": "tf2_msgs/msg/TFMessage",
             "/clock": "rosgraph_msgs/msg/Clock"}
    for t, ty in types.items():
        msgs = got[t]
        assert len(msgs) == 201 and msgs[0][1] == ty, (t, len(msgs))
        assert [x[0] for x in msgs] == [k * 10_000_000 for k in range(201)]
        assert all(stamp_of(m) == x for x, _, m in msgs)
    assert len(got["/vehicle/command"]) == 200 and len(got["/tf_static"]) == 1
    rep = resim(out)
    assert rep.exact and rep.version_match and rep.commands_used == 200 and rep.commands_missing == 0
    assert set(rep.streams) == {"odom", "pose", "tire_states", "suspension_state", "powertrain_state",
                                "steering_state", "imu", "joint_states", "tf", "clock"}
    for s in rep.streams.values():
        assert s.compared == 201 and s.unmatched == 0 and s.max_deviation == 0.0, rep.format()


def test_writer_finishes_the_file_when_an_exception_escapes(tmp_path):
    """BagWriter as a context manager (the recorder closes it in ``finally`` the same way):
    an exception while recording still leaves a complete, indexed file."""
    from vehicle_sim.bag import BagWriter, info

    out = tmp_path / "exc.mcap"
    with pytest.raises(RuntimeError, match="boom"):
        with BagWriter(out) as w:
            w.add_topic("/clock", "rosgraph_msgs/msg/Clock")
            for k in range(10):
                w.write("/clock", b"\x00\x01\x00\x00" + k.to_bytes(4, "little") + bytes(4), k * NS)
            raise RuntimeError("boom")
    assert has_summary(out)
    d = info(out)
    assert d["complete"] and d["messages"] == 10 and d["duration_s"] == 9.0
    assert [ts for ts, _, _ in rosbags_read(out)["/clock"]] == [k * NS for k in range(10)]


def test_recover_of_a_file_cut_anywhere_keeps_exactly_the_complete_chunks(tmp_path):
    """A file cut at any byte -- inside the header, the metadata, a chunk's header or data,
    one byte short of a chunk's end, exactly at it, inside its message index, inside the
    footer -- is recovered to exactly the messages of the chunks that end before the cut
    (chunk extents from the intact file's summary, messages read back by the mcap
    package's own reader), byte for byte, with the metadata when it was complete."""
    from mcap.reader import make_reader

    from vehicle_sim.bag import BagWriter, recover, scan

    per_chunk, n_chunks = 25, 6
    whole = tmp_path / "whole.mcap"
    sent = []
    with BagWriter(whole) as w:
        w.add_metadata("vehicle_sim", {"run": "cut"})
        w.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        for c in range(n_chunks):
            for k in range(per_chunk):
                i = c * per_chunk + k
                sent.append((i * 1_000_000, b"\x00\x01\x00\x00" + i.to_bytes(4, "little") + bytes(4)))
                w.write("/clock", sent[-1][1], sent[-1][0])
            w.flush_chunk()
    with open(whole, "rb") as f:
        chunks = sorted(make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset)
    assert len(chunks) == n_chunks
    data = whole.read_bytes()
    ends = [c.chunk_start_offset + c.chunk_length for c in chunks]
    cuts = {12, chunks[0].chunk_start_offset - 3, chunks[0].chunk_start_offset, len(data) - 20}
    for c, end in zip(chunks, ends):
        cuts |= {c.chunk_start_offset + 20, (c.chunk_start_offset + end) // 2, end - 1, end, end + 5}
    for cut in sorted(cuts):
        broken, fixed = tmp_path / f"cut_{cut}.mcap", tmp_path / f"fixed_{cut}.mcap"
        broken.write_bytes(data[:cut])
        complete = sum(e <= cut for e in ends)
        res = recover(broken, fixed)
        with open(fixed, "rb") as f:
            got = [(m.log_time, m.data) for _, _, m in make_reader(f).iter_messages()]
        assert res["chunks"] == complete and got == sent[:complete * per_chunk], \
            f"cut at byte {cut} of {len(data)}: {len(got)} messages, {res['chunks']} chunks ({res['problem']})"
        fixed_scan = scan(fixed)
        assert fixed_scan.complete
        assert dict(fixed_scan.metadata).get("vehicle_sim") == (
            {"run": "cut"} if cut >= chunks[0].chunk_start_offset else None), cut
        assert scan(broken).complete == (cut == len(data) - 20), cut     # only the footer cut has DataEnd


def _launch(env, scenario, out, *args, timeout=180):
    p = subprocess.run([sys.executable, "-m", "vehicle_sim.cli", "launch", str(scenario), "--output", str(out),
                        *args], env=env, capture_output=True, text=True, timeout=timeout, cwd=str(REPO))
    return p.returncode, p.stdout + p.stderr


def _need_launcher():
    try:
        import vehicle_sim.cli  # noqa: F401
        import vehicle_sim.sim_node  # noqa: F401
        import driver_nodes.driver_node  # noqa: F401
    except ImportError as e:
        pytest.skip(f"the simulator graph is not available: {e}")


@pytest.mark.timeout(240)
def test_lockstep_run_of_the_simulator_node_resimulates_to_zero(ros_env, tmp_path):
    """`vsim launch` (simulator node + driver node + this recorder, lockstep) -> the
    recording holds the simulator's parameters and the scenario; `vsim resim` rebuilds the
    run from them and reports zero deviation on every recorded stream."""
    _need_launcher()
    sc = tmp_path / "dlc.yaml"
    sc.write_text("name: dlc_test\nvehicle: paper_double_wishbone\ninitial: {speed: 16.7, gear: 3}\n"
                  "driver: {type: double_lane_change, speed: 16.7, gear: 3, offset: 3.5}\n"
                  "duration: 3.0\nmode: lockstep\n"
                  "record: {topics: [odom, pose, tire_states, suspension_state, powertrain_state, imu, "
                  "joint_states, command, /tf, /clock]}\n")
    out = tmp_path / "lockstep.mcap"
    code, log = _launch(ros_env, sc, out)
    assert code == 0, log
    from vehicle_sim.bag import BagReader
    from vehicle_sim.tools.resim import resim

    r = BagReader(out)
    node = r.metadata("vehicle_sim.sim_node")
    assert json.loads(node["parameters"])["mode"] == "lockstep", "simulator parameters not stored"
    assert "vehicle_yaml" in r.metadata("vehicle_sim") and r.metadata("vehicle_sim")["scenario_name"] == "dlc_test"
    rep = resim(out)
    print(rep.format())
    assert rep.exact and rep.commands_missing == 0 and rep.commands_used == 300, rep.format()
    assert {"odom", "tire_states", "suspension_state", "powertrain_state", "imu", "joint_states", "tf",
            "clock", "pose"} <= set(rep.streams)
    for s in rep.streams.values():
        assert s.compared == s.recorded == 301 and s.max_deviation == 0.0, rep.format()
    p = subprocess.run([sys.executable, "-m", "vehicle_sim.tools.resim", str(out), "--tolerance", "0"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr


@pytest.mark.timeout(240)
def test_fast_mode_all_topics_nothing_lost(ros_env, tmp_path):
    """The simulator in fast mode (as fast as the CPU allows) publishing every topic at
    the highest rate there is (publish rate = physics rate, 1 kHz), every topic recorded:
    each state topic, /tf and /clock holds exactly what the simulator published (its
    summary's publish count), in order, without duplicates."""
    _need_launcher()
    sc = tmp_path / "fast.yaml"
    sc.write_text("name: fast_test\nvehicle: paper_double_wishbone\ninitial: {speed: 16.7, gear: 3}\n"
                  "driver: {type: double_lane_change, speed: 16.7, gear: 3, offset: 3.5}\n"
                  "duration: 5.0\nmode: fast\nrates: {physics: 1000, publish: 1000, control: 100}\n"
                  "record: {topics: all}\n")
    out = tmp_path / "fast.mcap"
    code, log = _launch(ros_env, sc, out)
    assert code == 0, log
    line = next(ln for ln in log.splitlines() if "vehicle_sim summary:" in ln)
    summary = json.loads(line.split("vehicle_sim summary:", 1)[1])
    published = summary["publishes"]
    assert summary["mode"] == "fast" and published == 5001
    from vehicle_sim.bag import BagReader

    import numpy as np

    r = BagReader(out)
    counts = {t: ti.count for t, ti in r.topics.items()}
    print("published", published, "recorded", counts, "real-time factor", summary["real_time_factor"])
    for t in ("/vehicle/odom", "/vehicle/pose", "/vehicle/tire_states", "/vehicle/suspension_state",
              "/vehicle/powertrain_state", "/vehicle/imu", "/vehicle/joint_states", "/tf", "/clock"):
        stamps = r.columns(t)["stamp"]
        assert counts[t] == published, f"{t}: recorded {counts[t]} of {published}"
        assert np.array_equal(stamps, np.arange(published) * 1_000_000), f"{t}: gaps or duplicates"
    assert counts["/tf_static"] == 1 and counts["/vehicle/command"] >= summary["commands_received"]


@pytest.mark.timeout(120)
def test_in_process_tap_records_everything_the_node_emits(rclpy_context, tmp_path):
    """TapRecorder.attach on a SimNode (fast mode, no driver: the watchdog's safe command
    acts at 0.5 s): every published message is in the file, the node's parameters are
    stored, and resim reproduces the run exactly (watchdog included)."""
    _need_launcher()
    from vehicle_sim.recorder import TapRecorder
    from vehicle_sim.tools.resim import resim
    from vehicle_sim.ros.sim_node import SimNode

    node = SimNode(context=rclpy_context, args=["--ros-args", "-r", "__ns:=/vehicle", "-p", "mode:=fast",
                                                "-p", "duration:=2.0", "-p", "initial.speed:=10.0",
                                                "-p", "initial.gear:=3"])
    out = tmp_path / "tap.mcap"
    try:
        rec = TapRecorder.attach(node, out)
        assert node.run() == 0
        counts = rec.close()
    finally:
        node.executor.shutdown()
        node.node.destroy_node()
    n = node.stats["publishes"]
    assert n == 201
    for t in ("/vehicle/odom", "/vehicle/tire_states", "/vehicle/joint_states", "/tf", "/clock"):
        assert counts[t] == n
    rep = resim(out)
    assert rep.config_source == ["sim_parameters"] and rep.watchdog_engagements == 1
    assert rep.max_deviation == 0.0 and all(s.compared == n for s in rep.streams.values()), rep.format()


def _without_resends(log_times, datas):
    """(log times, messages) without consecutive repeats of the same message at the same time."""
    out_t, out_d = [], []
    for t, d in zip(log_times, datas):
        if not (out_d and out_d[-1] == d and out_t[-1] == t):
            out_t.append(int(t))
            out_d.append(d)
    return out_t, out_d


@pytest.mark.timeout(400)
def test_two_lockstep_recordings_are_byte_identical_on_every_topic(ros_env, tmp_path):
    """The same lockstep scenario recorded twice (`vsim launch`, every topic), once with the
    driver in its own process and once in the simulator's (``--compose``, ros/container.py):
    every topic holds the same messages, byte for byte, at the same log times -- /tf_static
    too, whose padding used to be uninitialised. (Lockstep re-sends the state of a period while its
    command is late, lockstep_resend wall s; a re-send repeats the message before it byte
    for byte, and how many there are depends on wall time: they are compared once.)
    Diagnostics carry wall-clock figures (real-time
    factor, lateness) and come at a wall-clock rate, so they are the one topic that differs;
    their bytes are still canonical (zero padding: re-encoding the content gives them)."""
    _need_launcher()
    from rclpy.serialization import deserialize_message

    from vehicle_sim.bag import BagReader
    from vehicle_sim.bag.cdr import serialize
    from vehicle_sim.ros.sim_layouts import message_class

    sc = tmp_path / "dlc.yaml"
    sc.write_text("name: repro\nvehicle: paper_double_wishbone\ninitial: {speed: 16.7, gear: 3}\n"
                  "driver: {type: double_lane_change, speed: 16.7, gear: 3, offset: 3.5}\n"
                  "duration: 2.0\nmode: lockstep\nrecord: {topics: all}\n")
    runs = []
    for i in range(2):
        out = tmp_path / f"run{i}.mcap"
        code, log = _launch(ros_env, sc, out, *(["--compose"] if i else []))
        assert code == 0, log
        assert ("vehicle_sim.ros.container" in log) == bool(i), log
        runs.append(BagReader(out))
    a, b = runs
    assert set(a.topics) == set(b.topics) and "/tf_static" in a.topics and "/vehicle/command" in a.topics
    for topic in sorted(a.topics):
        (ta, da), (tb, db) = a.messages(topic), b.messages(topic)
        if topic.endswith("/diagnostics"):
            cls = message_class(a.topics[topic].type)
            for d in da + db:      # (DDS pads each payload with zeros to a multiple of 4 bytes)
                e = serialize(deserialize_message(d, cls))
                assert d[:len(e)] == e and not any(d[len(e):]) and len(d) - len(e) < 4, "padding not zero"
            continue
        (ta, da), (tb, db) = _without_resends(ta, da), _without_resends(tb, db)
        assert len(da) == len(db) > 0, f"{topic}: {len(da)} vs {len(db)} messages"
        assert ta == tb, f"{topic}: log times differ"
        same = [x == y for x, y in zip(da, db)]
        assert all(same), f"{topic}: message {same.index(False)} differs"
    assert len(a.messages("/vehicle/odom")[1]) == 201


def _recorder_child(launch_pid):
    """The pid of the recorder a `vsim launch` started (its child), or None."""
    try:
        kids = Path(f"/proc/{launch_pid}/task/{launch_pid}/children").read_text().split()
    except OSError:
        return None
    for pid in kids:
        try:
            if "vehicle_sim.ros.recorder" in Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace"):
                return int(pid)
        except OSError:
            continue
    return None


def _launch_with_stalled_recorder(env, tmp_path, stall_s, duration=20.0, extra=(), interrupt_after=None):
    """`vsim launch --strict-recording` of a lockstep run recording odom, imu, /tf and
    /clock, its recorder stopped (SIGSTOP: a process the scheduler starves) for ``stall_s``
    wall s from the start of the simulation (None: until the simulator has exited);
    ``extra``: more arguments of vsim launch; ``interrupt_after``: SIGINT to vsim launch
    (Ctrl-C) that many wall s into the stall, which then starts once the simulation time
    advances (the launcher's progress lines; "simulation running" comes when ~/resume is
    answered, and the simulator may still wait for its subscribers to match: a Ctrl-C
    there, seen under two CPU hogs, stopped it before its first state); (exit code,
    output, the simulator's summary, BagReader)."""
    sc = tmp_path / "stall.yaml"
    sc.write_text("name: stall\nvehicle: paper_double_wishbone\ninitial: {speed: 16.7, gear: 3}\n"
                  "driver: {type: double_lane_change, speed: 16.7, gear: 3, offset: 3.5}\n"
                  f"duration: {duration}\nmode: lockstep\nrecord: {{topics: [odom, imu, /tf, /clock]}}\n")
    out = tmp_path / "stall.mcap"
    started = "simulation running" if interrupt_after is None else "vsim: simulation time "
    progress = () if interrupt_after is None else ("--progress", "0.1")
    p = subprocess.Popen([sys.executable, "-m", "vehicle_sim.cli", "launch", str(sc), "--output", str(out),
                          "--strict-recording", *progress, *extra],
                         env=env, cwd=str(REPO), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines, running, ended = [], threading.Event(), threading.Event()

    def read():
        for ln in p.stdout:
            lines.append(ln)
            if started in ln:
                running.set()
            if "vehicle_sim summary:" in ln:
                ended.set()
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        assert running.wait(120), "".join(lines)
        rec = _recorder_child(p.pid)
        assert rec is not None, "".join(lines)
        os.kill(rec, signal.SIGSTOP)
        if interrupt_after is not None:
            time.sleep(interrupt_after)
            p.send_signal(signal.SIGINT)
        if stall_s is None:
            ended.wait(120)
        else:
            time.sleep(stall_s)
        os.kill(rec, signal.SIGCONT)
        p.wait(240)
    finally:
        if p.poll() is None:
            p.kill()
        p.wait()
        reader.join(10)
    log = "".join(lines)
    line = next(ln for ln in log.splitlines() if "vehicle_sim summary:" in ln)
    from vehicle_sim.bag import BagReader

    return p.returncode, log, json.loads(line.split("vehicle_sim summary:", 1)[1]), BagReader(out)


@pytest.mark.timeout(300)
def test_a_recorder_starved_for_seconds_in_lockstep_loses_nothing(ros_env, tmp_path):
    """Nothing paces lockstep but the simulator and its controller: a recorder whose process
    does not run for 2 s (SIGSTOP; a loaded machine does the same for shorter spells) came
    back to a writer history 50 deep that had overwritten what it had not taken. Lockstep's
    automatic history is deep (10000): the recording holds every period of the run, on
    each topic, and the simulator reports no unacknowledged topic."""
    _need_launcher()
    import numpy as np

    code, log, summary, r = _launch_with_stalled_recorder(ros_env, tmp_path, 2.0)
    assert code == 0, log
    assert summary["unacknowledged_topics"] == [], log
    want = np.arange(2001, dtype=np.int64) * 10_000_000             # 20 s at 100 Hz
    for topic in ("/vehicle/odom", "/vehicle/imu", "/tf", "/clock"):
        stamps = np.unique(r.columns(topic)["stamp"])                 # (lockstep re-sends repeat a stamp)
        assert len(stamps) == len(want) and np.array_equal(stamps, want), \
            f"{topic}: {len(stamps)} of {len(want)} periods recorded"
    # the launcher checked the file the same way (vehicle_sim.sim.streams)
    assert "every message the simulator published on its 4 state streams" in log, log


@pytest.mark.timeout(300)
def test_ctrl_c_with_a_recorder_far_behind_loses_nothing_up_to_the_stop(ros_env, tmp_path):
    """Ctrl-C to vsim launch while its recorder is stopped (SIGSTOP, 2 s) and so far behind:
    the simulator stops at the next period with its context alive, waits for its readers
    to acknowledge, and the launcher stops the recorder only once the simulator has exited.
    The recording holds every period from 0 to the simulator's last instant, on each topic
    (with rclpy's signal handler the simulator exited at once, and the recorder, signalled
    with it, closed its file without the tail)."""
    _need_launcher()
    import numpy as np

    code, log, summary, r = _launch_with_stalled_recorder(ros_env, tmp_path, 2.0, duration=60.0,
                                                          interrupt_after=0.5)
    assert code == 0, log                       # --strict-recording: the file is complete
    assert summary["stopped_by"] == "SIGINT", summary
    assert 0.0 < summary["sim_time"] < 60.0, summary
    assert summary["unacknowledged_topics"] == [], log
    want = np.arange(round(summary["sim_time"] * 100) + 1, dtype=np.int64) * 10_000_000
    for topic in ("/vehicle/odom", "/vehicle/imu", "/tf", "/clock"):
        stamps = np.unique(r.columns(topic)["stamp"])
        assert np.array_equal(stamps, want), f"{topic}: {len(stamps)} of {len(want)} periods recorded"
    assert "every message the simulator published on its 4 state streams" in log, log


@pytest.mark.timeout(300)
def test_a_recorder_stopped_past_the_end_is_reported_and_the_simulator_exits(ros_env, tmp_path):
    """A reader that has not acknowledged the last messages when the run ends (here a
    recorder stopped until the simulator is gone) holds the simulator's exit for
    ``exit_ack_timeout`` s at most (2 s here, given to vsim launch; automatic: 10 s in
    lockstep); the simulator names the topics in its summary
    (``unacknowledged_topics``) and its log, and the launcher warns that the recording
    may lack messages on them; with --strict-recording its exit status says so (4)."""
    _need_launcher()
    code, log, summary, r = _launch_with_stalled_recorder(ros_env, tmp_path, None, duration=5.0,
                                                          extra=("-p", "exit_ack_timeout:=2.0"))
    assert code == 4, log               # --strict-recording: the run ended normally, its file lacks messages
    assert "FAILED: the recording lacks messages (--strict-recording): exit code 4" in log, log
    assert summary["sim_time"] == pytest.approx(5.0), log
    assert "/vehicle/odom" in summary["unacknowledged_topics"], summary
    assert "had not acknowledged the last messages within 2 s" in log, log
    assert "the recording may lack messages on" in log, log
    # and the file, checked by the launcher, lacks them indeed: the end of the run, or all
    # of it (under two CPU hogs the recorder was stopped before it took a message)
    assert "lacks messages the simulator published: " in log, log
    assert "/vehicle/odom: no messages" in log or "s of a run from 0 to 5 s" in log, log
