"""The simulator node's parameters for a recording's metadata (``ros/recorder.py``):
fetched over its parameter services without blocking the recorder's executor."""

from __future__ import annotations

import json
import os

from ..bag.metadata import read_text
from .util import PendingCall


class SimParameters:
    """Fetches the simulator node's parameters over its parameter services, without
    blocking the recorder's executor (a timer steps list -> get -> store), and stores them
    with the text of the vehicle and scenario files they name in the metadata record
    ``vehicle_sim.sim_node`` (what ``vsim resim`` rebuilds a run from).

    ``want``: ``"auto"`` (the first node named ``sim``), a node name or a fully qualified
    name. ``store(name, record)`` writes the record; ``log(text)`` reports."""

    TRIES = 400                   # x 0.05 s: how long to wait for the services to be offered
    RESEND = None                 # s without an answer before a request is sent again (None: util.CALL_RESEND)
    RESENDS = 10                  # then it gives up (the node is gone)

    def __init__(self, node, want, store, log):
        self.node, self.want, self.store, self.log = node, want, store, log
        self.state = "search"     # -> listing -> wait_list -> wait_get -> done
        self.fqn = None

    @property
    def busy(self):
        """Found the node and still fetching (the recorder holds its gate meanwhile)."""
        return self.state in ("listing", "wait_list", "wait_get")

    def search(self):
        """Look for the node in the graph; once found, start fetching."""
        if self.state != "search":
            return
        try:
            nodes = self.node.get_node_names_and_namespaces()
        except Exception:  # noqa: BLE001 - context shutting down
            return
        want = self.want
        for name, ns in nodes:
            f = (ns.rstrip("/") + "/" + name) if ns != "/" else "/" + name
            if (want == "auto" and name == "sim") or f == want or (want != "auto" and name == want):
                self.fqn = f
                break
        if self.fqn is None:
            return
        from rcl_interfaces.srv import GetParameters, ListParameters

        self.state = "listing"
        self._list_cli = self.node.create_client(ListParameters, f"{self.fqn}/list_parameters")
        self._get_cli = self.node.create_client(GetParameters, f"{self.fqn}/get_parameters")
        self._tries = 0
        self._timer = self.node.create_timer(0.05, self._step)

    def _step(self):
        from rcl_interfaces.srv import GetParameters, ListParameters

        if self.state == "listing":
            self._tries += 1
            if self._tries > self.TRIES:
                self._no_answer()
            elif self._list_cli.service_is_ready():
                self._send(self._list_cli, ListParameters.Request())
                self.state = "wait_list"
        elif self.state in ("wait_list", "wait_get") and not self._call.done():
            self._resend()
        elif self.state == "wait_list":
            try:
                self._names = list(self._call.result().result.names)
            except Exception as e:  # noqa: BLE001
                self._done(f"{self.fqn}: list_parameters failed ({e})")
                return
            self._send(self._get_cli, GetParameters.Request(names=self._names))
            self.state = "wait_get"
        elif self.state == "wait_get":
            try:
                values = self._call.result().values
                params = {n: _param_value(v) for n, v in zip(self._names, values)}
            except Exception as e:  # noqa: BLE001
                self._done(f"{self.fqn}: get_parameters failed ({e})")
                return
            self.store("vehicle_sim.sim_node", self.record(params))
            self._done(f"stored the parameters of {self.fqn} ({len(params)} parameters)")

    def _send(self, cli, request):
        self._call = PendingCall(cli, lambda: request, self.RESEND)

    def _resend(self):
        """A request without an answer is sent again when overdue (util.PendingCall: a
        ready client does not mean its answer can be delivered yet), at most RESENDS
        times."""
        if not self._call.overdue():
            return
        if self._call.sends > self.RESENDS:
            self._no_answer()
            return
        self._call.send()

    def _no_answer(self):
        self._done(f"{self.fqn}: parameter services did not answer; its configuration is not stored")

    def record(self, params):
        """The metadata record: the parameters (JSON) and the vehicle and scenario texts."""
        rec = {"node": self.fqn, "parameters": json.dumps(params, sort_keys=True)}
        for key, pname in (("vehicle_yaml", "vehicle"), ("scenario", "scenario")):
            v = params.get(pname)
            if isinstance(v, str) and v:
                p = v
                if pname == "vehicle" and not os.path.isfile(p):
                    try:
                        from ..config import scenario as S

                        p = S.resolve_vehicle(v, os.getcwd(), "vehicle")
                    except Exception:  # noqa: BLE001
                        p = None
                if p and os.path.isfile(p):
                    if pname == "vehicle":          # self-contained: a base it extends may move
                        from ..config.vehicle import resolved_yaml_text

                        rec[key] = resolved_yaml_text(p)
                    else:
                        rec[key] = read_text(p)
                    rec[f"{key.split('_')[0]}_path"] = os.path.abspath(p)
        return rec

    def _done(self, message):
        self.log(message)
        self.state = "done"
        try:
            self._timer.cancel()
            self.node.destroy_timer(self._timer)
        except Exception:  # noqa: BLE001
            pass


def _param_value(v):
    """rcl_interfaces/ParameterValue -> Python value."""
    t = v.type
    return {1: lambda: v.bool_value, 2: lambda: v.integer_value, 3: lambda: v.double_value,
            4: lambda: v.string_value, 5: lambda: list(v.byte_array_value),
            6: lambda: list(v.bool_array_value), 7: lambda: list(v.integer_array_value),
            8: lambda: list(v.double_array_value), 9: lambda: list(v.string_array_value)}.get(t, lambda: None)()
