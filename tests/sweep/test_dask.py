"""Sweeps on a real Dask LocalCluster (scheduler and worker processes on 127.0.0.1):
failures are recorded and the sweep goes on, a killed worker's run is retried, a
resumed sweep runs only what is missing, and the same seed gives the same metrics.

Runs are tiny (1 s of simulation time); bounds on wall time are generous because the
machine is shared."""


import contextlib
import json
import os
import signal
import subprocess
import sys
import time

import pyarrow.parquet as pq
import pytest
import yaml

from vehicle_sim.sweep import execute as X
from vehicle_sim.sweep import expansion as E
from vehicle_sim.sweep import results as R
from vehicle_sim.sweep import spec as S
from vehicle_sim.sweep import variant as V
from vehicle_sim.sweep.runner import client_for, run_runs

pytestmark = pytest.mark.processes

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


def write(tmp_path, raw, name="s.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(raw))
    return str(p)


def scenario_sweep(n, seed=4, **over):
    raw = {"base": {"scenario": "step_steer"}, "design": {"method": "random", "samples": n}, "seed": seed,
           "parameters": {"driver.amplitude": {"distribution": {"uniform": [0.1, 0.5]}},
                          "driver.t_step": {"values": [0.2]},
                          "scenario.duration": {"values": [1.0]},
                          "scenario.road.friction": {"distribution": {"normal": {"mean": 0.9, "std": 0.1,
                                                                                  "high": 1.0}}}},
           "metrics": {"peak_yaw_rate": {"channel": "yaw_rate", "stat": "max", "abs": True},
                       "peak_ay": {"channel": "lateral_acceleration", "stat": "max", "abs": True},
                       "final_speed": {"channel": "speed", "stat": "final"},
                       "slid": {"channel": "sliding_wheels", "stat": "any_above", "threshold": 0.5}},
           "timeout": 120, "retries": 2}
    raw.update(over)
    return raw


def rows(out):
    return pq.read_table(os.path.join(out, R.RUNS)).to_pylist()


def run_sweep(path, out, workers=2, on_row=None, grace=10.0):
    sw = S.load(path)
    runs = E.expand(sw, V.base_tree(sw))
    store = R.ResultStore(out, sw, len(runs))
    with client_for(workers, retries=sw.retries) as client:
        run_runs(client, sw, runs, store, on_row=on_row and (lambda row: on_row(client, row)), grace=grace)
    store.close()
    return sw, runs


@pytest.mark.timeout(600)
def test_runs_that_raise_hang_or_kill_their_worker_are_recorded_and_the_sweep_goes_on(tmp_path):
    fail = {"2": "raise", "5": "hang", "8": "die"}
    raw = {"base": {"function": os.path.join(HERE, "injected.py") + ":run", "params": {"fail": fail}},
           "design": {"method": "grid"}, "parameters": {"params.amplitude": [0.1 + 0.02 * i for i in range(12)]},
           "metrics": {"peak_yaw_rate": {"value": "peak_yaw_rate"}}, "timeout": 15, "retries": 1}
    # (15 s: the first good run on each fresh worker, the two at the start and the three
    # started after the hang and the deaths, loads vehicle_sim and the compiled core inside
    # its timeout, a few seconds on a loaded machine)
    sw, runs = run_sweep(write(tmp_path, raw), str(tmp_path / "out"), grace=4.0)
    got = rows(tmp_path / "out")
    assert [r["index"] for r in got] == list(range(12))                     # every run accounted for, once
    status = {r["index"]: r["status"] for r in got}
    assert status == {i: {2: "error", 5: "timeout", 8: "failed"}.get(i, "ok") for i in range(12)}
    err = {r["index"]: r["error"] for r in got}
    assert "ValueError: injected failure in run 2" in err[2]
    assert "timeout 15 s" in err[5] and "was restarted" in err[5]
    assert "killed its worker 2 times" in err[8]
    assert [r["attempts"] for r in got if r["index"] == 8] == [2]
    ok = [r for r in got if r["status"] == "ok"]
    assert all(r["peak_yaw_rate"] > 0.01 for r in ok)
    # a larger step steer turns faster: the runs really simulated their own amplitude
    ok.sort(key=lambda r: r["params.amplitude"])
    assert all(a["peak_yaw_rate"] < b["peak_yaw_rate"] for a, b in zip(ok, ok[1:]))


@pytest.mark.timeout(600)
def test_a_worker_killed_mid_sweep_has_its_run_retried_on_another_worker(tmp_path):
    raw = scenario_sweep(16)
    # runs long enough that the one picked is still running when the kill lands (with 1 s
    # runs on a loaded machine it once finished first: no retry to see)
    raw["parameters"]["scenario.duration"] = {"values": [6.0]}
    killed = {}

    def kill_one(client, row):
        if killed or row["index"] < 0 or len(killed) > 0:
            return
        running = client.run(X.current_runs)
        pids = client.run(os.getpid)
        busy = sorted(((s, a, i) for a, r in running.items() for i, s in r.items()))
        if busy:
            _, addr, index = busy[0]          # the most recently started: the most time left
            killed.update(pid=pids[addr], index=index)
            os.kill(pids[addr], signal.SIGKILL)

    sw, runs = run_sweep(write(tmp_path, raw), str(tmp_path / "out"), on_row=kill_one)
    got = rows(tmp_path / "out")
    assert killed, "no run was executing when a result came in"
    assert [r["index"] for r in got] == list(range(16))
    assert {r["status"] for r in got} == {"ok"}
    victim = next(r for r in got if r["index"] == killed["index"])
    assert victim["attempts"] == 2
    assert not victim["worker"].endswith(f":{killed['pid']}")


@pytest.mark.timeout(600)
def test_a_run_past_its_timeout_is_stopped_and_recorded(tmp_path):
    raw = scenario_sweep(4, timeout=6)
    raw["design"] = {"method": "zip"}
    raw["parameters"] = {"driver.amplitude": [0.2, 0.3, 0.4, 0.5], "driver.t_step": [0.2] * 4,
                         "scenario.duration": [1.0, 1.0, 1e5, 1.0]}
    run_sweep(write(tmp_path, raw), str(tmp_path / "out"))
    got = rows(tmp_path / "out")
    assert [r["status"] for r in got] == ["ok", "ok", "timeout", "ok"]
    assert "exceeded its timeout" in got[2]["error"] and got[2]["wall_time"] >= 6.0


@pytest.mark.timeout(600)
def test_two_sweeps_with_the_same_seed_give_identical_metrics_in_process_and_on_dask(tmp_path):
    path = write(tmp_path, scenario_sweep(6, seed=21))
    env = dict(os.environ)
    subprocess.run([sys.executable, "-m", "vehicle_sim.cli", "sweep", path, "--out", str(tmp_path / "a"),
                    "--workers", "0", "--quiet"], check=True, env=env, timeout=400)
    run_sweep(path, str(tmp_path / "b"))
    a, b = rows(tmp_path / "a"), rows(tmp_path / "b")
    metrics = ["peak_yaw_rate", "peak_ay", "final_speed", "slid"]
    assert [r["status"] for r in a] == ["ok"] * 6
    assert [[r[m] for m in metrics] for r in a] == [[r[m] for m in metrics] for r in b]     # bit for bit
    assert [r["seed"] for r in a] == [r["seed"] for r in b]
    assert len({r["driver.amplitude"] for r in a}) == 6
    other = write(tmp_path, scenario_sweep(6, seed=22), "other.yaml")
    assert [r.values for r in E.expand(S.load(other))] != [r.values for r in E.expand(S.load(path))]


@pytest.mark.timeout(600)
def test_resume_after_killing_the_sweep_process_reruns_only_the_missing_runs(tmp_path):
    n = 24
    path = write(tmp_path, scenario_sweep(n, seed=5))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "vehicle_sim.cli", "sweep", path, "--out", str(out), "--workers", "2", "--quiet"]
    p = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    journal = out / R.JOURNAL
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and len(R.read_journal(journal)) < 4 and p.poll() is None:
        time.sleep(0.2)
    os.killpg(p.pid, signal.SIGKILL)            # the sweep, its scheduler and its workers
    p.wait(30)
    first = R.read_journal(journal)
    assert 4 <= len(first) < n, f"{len(first)} runs done before the kill"
    r = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=400)
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"{n} runs, {len(first)} already done, {n - len(first)} to run" in r.stdout
    lines = [json.loads(x) for x in journal.read_text().splitlines() if x.strip().endswith("}")]
    second = [x["index"] for x in lines if x["session"] == 2]
    assert sorted(second) == sorted(set(range(n)) - set(first))            # only the missing ones
    got = rows(out)
    assert [x["index"] for x in got] == list(range(n)) and {x["status"] for x in got} == {"ok"}


def _free_port():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.timeout(600)
def test_a_sweep_runs_on_an_existing_scheduler_given_by_address(tmp_path):
    """The cluster set-up of docs/sweeps.md, on this host: dask scheduler + dask worker."""
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="2",
               DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION="1.0")
    bindir = os.path.dirname(sys.executable)
    procs = [subprocess.Popen([os.path.join(bindir, "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)]
    try:
        procs.append(subprocess.Popen([os.path.join(bindir, "dask"), "worker", addr, "--nworkers", "2", "--nthreads",
                                       "1", "--host", "127.0.0.1", "--no-dashboard"], env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        from distributed import Client

        with Client(addr, timeout=120) as c:             # both workers up before the sweep starts
            c.wait_for_workers(2, timeout=240)
        path = write(tmp_path, scenario_sweep(6, seed=8))
        r = subprocess.run([sys.executable, "-m", "vehicle_sim.cli", "sweep", path, "--out", str(tmp_path / "out"),
                            "--scheduler", addr, "--quiet"], capture_output=True, text=True, timeout=400)
        assert r.returncode == 0, r.stdout + r.stderr
        assert f"on {addr}" in r.stdout
        got = rows(tmp_path / "out")
        assert [x["status"] for x in got] == ["ok"] * 6
        assert len({x["worker"] for x in got}) == 2           # both worker processes ran runs
    finally:
        for p in reversed(procs):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
