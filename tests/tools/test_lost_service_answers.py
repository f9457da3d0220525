"""The launcher's service calls, the recorder's fetch of the simulator's parameters and
the test harness's calls of idempotent services re-send a request whose answer does not
come (Fast DDS drops a service reply it cannot deliver yet: "failed to send response
(timeout)"), and take the first answer. Fakes stand in for the rclpy node, clients and
executor: what is checked is the calling logic, not DDS."""
import json
import time

import pytest

from vehicle_sim.ros import graph
from vehicle_sim.ros import util as rosutil
from vehicle_sim.ros.sim_resume import ResumeGate


class _Future:
    def __init__(self, result=None):
        self._result = result

    def done(self):
        return self._result is not None

    def result(self):
        return self._result


class _Client:
    def __init__(self, answered):
        self.answered = answered            # which calls (0-based) get an answer
        self.calls = 0

    def service_is_ready(self):
        return True

    def call_async(self, request):
        k, self.calls = self.calls, self.calls + 1
        return _Future(f"answer to call {k}" if k in self.answered else None)


class _Node:
    def __init__(self, client):
        self.client = client

    def create_client(self, kind, name):
        return self.client

    def destroy_client(self, client):
        pass


class _Executor:
    def spin_once(self, timeout_sec):
        time.sleep(min(timeout_sec, 0.01))


class _Timer:
    def cancel(self):
        pass


class _RecorderNode:
    """The recorder's node as SimParameters uses it: a graph with /vehicle/sim in it and
    the given clients by service name."""

    def __init__(self, clients):
        self.clients = clients

    def get_node_names_and_namespaces(self):
        return [("sim", "/vehicle")]

    def create_client(self, kind, name):
        return self.clients[name.rsplit("/", 1)[1]]

    def create_timer(self, period, cb):
        return _Timer()

    def destroy_timer(self, timer):
        pass


def _graph(client):
    g = object.__new__(graph.LaunchGraph)
    g.node, g.executor = _Node(client), _Executor()
    return g


def test_a_lost_answer_is_asked_again_and_the_first_answer_counts(monkeypatch):
    monkeypatch.setattr(rosutil, "CALL_RESEND", 0.05)
    cli = _Client(answered={2})
    assert _graph(cli).trigger("/sim/resume", 10.0, lambda: True) == "answer to call 2"
    assert cli.calls == 3


def test_an_answer_in_time_is_not_asked_again(monkeypatch):
    monkeypatch.setattr(rosutil, "CALL_RESEND", 0.05)
    cli = _Client(answered={0})
    assert _graph(cli).trigger("/sim/resume", 10.0, lambda: True) == "answer to call 0"
    assert cli.calls == 1


def test_no_answer_gives_none_at_the_timeout_or_when_the_server_is_gone(monkeypatch):
    monkeypatch.setattr(rosutil, "CALL_RESEND", 0.05)
    t0 = time.monotonic()
    assert _graph(_Client(answered=set())).trigger("/sim/resume", 0.3, lambda: True) is None
    assert time.monotonic() - t0 < 5.0
    end = time.monotonic() + 0.2
    assert _graph(_Client(answered=set())).trigger("/sim/resume", 60.0, lambda: time.monotonic() < end) is None


def test_a_repeated_resume_while_pending_keeps_the_first_requests_time():
    class _Log:
        def warning(self, msg):
            pass

    class _Sub:
        def get_publisher_count(self):
            return 0

    gate = ResumeGate({"/vehicle/command": 1}, {}, {"/vehicle/command": _Sub()}, _Log())
    assert gate.request() is False
    first = gate.pending_since
    time.sleep(0.01)
    assert gate.request() is False
    assert gate.pending_since == first


def test_set_parameters_asks_again_too(monkeypatch):
    """The same for the launcher's parameter calls (--on-driver-exit safe sets the
    simulator's lockstep timeout): the refused ones' reasons from the first answer."""
    monkeypatch.setattr(rosutil, "CALL_RESEND", 0.05)

    class _Result:
        def __init__(self, ok, reason):
            self.successful, self.reason = ok, reason

    class _Answer:
        results = [_Result(True, ""), _Result(False, "read-only")]

    class _ParamClient(_Client):
        def call_async(self, request):
            assert [p.name for p in request.parameters] == ["lockstep_timeout", "mode"]
            k, self.calls = self.calls, self.calls + 1
            return _Future(_Answer() if k in self.answered else None)

    cli = _ParamClient(answered={1})
    assert _graph(cli).set_parameters("/vehicle/sim", {"lockstep_timeout": 0.5, "mode": "fast"}, 10.0,
                                      lambda: True) == ["read-only"]
    assert cli.calls == 2


def test_the_recorders_parameter_fetch_asks_again_and_stores_the_record(monkeypatch):
    """ros/sim_parameters.SimParameters: list_parameters' first answer is lost, then
    get_parameters' first answer too; both are asked again and the record is stored."""
    from vehicle_sim.ros import sim_parameters as SP

    monkeypatch.setattr(SP.SimParameters, "RESEND", 0.0)

    class _Names:
        names = ["mode", "physics_rate"]

    class _Listed:
        result = _Names()

    class _Value:
        def __init__(self, t, **kw):
            self.type = t
            for k, v in kw.items():
                setattr(self, k, v)

    class _Got:
        values = [_Value(4, string_value="lockstep"), _Value(3, double_value=1000.0)]

    class _Svc(_Client):
        def __init__(self, answer):
            super().__init__(answered={1})
            self.answer = answer

        def call_async(self, request):
            k, self.calls = self.calls, self.calls + 1
            return _Future(self.answer if k in self.answered else None)

    clients = {"list_parameters": _Svc(_Listed()), "get_parameters": _Svc(_Got())}

    stored, said = {}, []
    fetch = SP.SimParameters(_RecorderNode(clients), "auto", lambda name, rec: stored.update({name: rec}), said.append)
    fetch.search()
    for _ in range(10):
        if fetch.state == "done":
            break
        fetch._step()
    assert fetch.state == "done", (fetch.state, said)
    assert clients["list_parameters"].calls == 2 and clients["get_parameters"].calls == 2
    rec = stored["vehicle_sim.sim_node"]
    assert rec["node"] == "/vehicle/sim"
    assert json.loads(rec["parameters"]) == {"mode": "lockstep", "physics_rate": 1000.0}
    assert said == ["stored the parameters of /vehicle/sim (2 parameters)"]


def test_the_recorders_parameter_fetch_gives_up_on_a_node_that_never_answers(monkeypatch):
    from vehicle_sim.ros import sim_parameters as SP

    monkeypatch.setattr(SP.SimParameters, "RESEND", 0.0)

    said = []
    silent = {"list_parameters": _Client(answered=set()), "get_parameters": _Client(answered=set())}
    fetch = SP.SimParameters(_RecorderNode(silent), "auto", lambda name, rec: None, said.append)
    fetch.search()
    for _ in range(SP.SimParameters.RESENDS + 5):
        fetch._step()
    assert fetch.state == "done" and not fetch.busy
    assert said == ["/vehicle/sim: parameter services did not answer; its configuration is not stored"]


def test_pending_call_takes_the_first_answer_of_any_send(monkeypatch):
    """util.PendingCall, which both of the above use: overdue only without an answer and
    after ``resend`` s; an answer to an earlier send counts as well as the latest's."""
    cli = _Client(answered={0})
    futures = []

    class _Late(_Client):
        def call_async(self, request):
            f = _Future(None)
            futures.append(f)
            self.calls += 1
            return f

    late = _Late(answered=set())
    call = rosutil.PendingCall(late, lambda: "request", resend=0.05)
    assert call.sends == 1 and not call.done() and not call.overdue()
    time.sleep(0.06)
    assert call.overdue()
    call.send()
    assert call.sends == 2 and not call.overdue()
    futures[0]._result = "late answer to the first send"
    assert call.done() and call.result() == "late answer to the first send" and not call.overdue()
    answered = rosutil.PendingCall(cli, lambda: "request", resend=0.0)
    assert answered.done() and not answered.overdue() and answered.result() == "answer to call 0"


class _Trigger:
    Request = object


def _test_env(client, monkeypatch):
    from vehicle_sim.ros import harness

    monkeypatch.setattr(harness, "SERVICE_SETTLE", 0.0)
    env = object.__new__(harness.RosTestEnv)
    env.node, env.executor = _Node(client), _Executor()
    env._clients, env.procs, env.collectors = {}, [], []
    return env


def test_the_test_harness_asks_an_idempotent_service_again(monkeypatch):
    """RosTestEnv.call re-sends ~/resume (a repeat is a no-op) while no answer comes."""
    monkeypatch.setattr(rosutil, "CALL_RESEND", 0.05)
    cli = _Client(answered={2})
    assert _test_env(cli, monkeypatch).call("/vehicle/sim/resume", _Trigger, timeout=10.0) == "answer to call 2"
    assert cli.calls == 3


def test_the_test_harness_sends_a_step_once(monkeypatch):
    """~/step is not idempotent (each request steps a period): one request, and a timeout
    that says what it waited for."""
    monkeypatch.setattr(rosutil, "CALL_RESEND", 0.05)
    cli = _Client(answered=set())
    env = _test_env(cli, monkeypatch)
    with pytest.raises(AssertionError, match="response of /vehicle/sim/step"):
        env.call("/vehicle/sim/step", _Trigger, timeout=0.3)
    assert cli.calls == 1
