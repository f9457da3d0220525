"""The launcher's service calls re-send a request whose answer does not come (Fast DDS
drops a service reply it cannot deliver yet: "failed to send response (timeout)"), and
take the first answer. Fakes stand in for the rclpy client and executor: what is checked
is the calling logic, not DDS."""
import time

from vehicle_sim.ros import graph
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


def _graph(client):
    g = object.__new__(graph.LaunchGraph)
    g.node, g.executor = _Node(client), _Executor()
    return g


def test_a_lost_answer_is_asked_again_and_the_first_answer_counts(monkeypatch):
    monkeypatch.setattr(graph, "CALL_RESEND", 0.05)
    cli = _Client(answered={2})
    assert _graph(cli).trigger("/sim/resume", 10.0, lambda: True) == "answer to call 2"
    assert cli.calls == 3


def test_an_answer_in_time_is_not_asked_again(monkeypatch):
    monkeypatch.setattr(graph, "CALL_RESEND", 0.05)
    cli = _Client(answered={0})
    assert _graph(cli).trigger("/sim/resume", 10.0, lambda: True) == "answer to call 0"
    assert cli.calls == 1


def test_no_answer_gives_none_at_the_timeout_or_when_the_server_is_gone(monkeypatch):
    monkeypatch.setattr(graph, "CALL_RESEND", 0.05)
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
    monkeypatch.setattr(graph, "CALL_RESEND", 0.05)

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
