"""What a procedure returns: metrics with units, the channels it used, figures to draw.

A :class:`Result` is plain data (numbers, lists, numpy arrays): the report writer
(``proving.report``) turns it into Markdown, PNG, JSON and CSV; a parameter sweep
reads ``result.value("understeer_gradient_deg_per_g")`` directly. Figures are
declarative (:class:`Figure` of :class:`Panel` of :class:`Series`) so that a procedure
never imports matplotlib and a sweep that wants no plots pays nothing for them.

A metric the model cannot provide for a run (a steering-wheel torque gradient when
the outputs have no steering-wheel torque) has ``value None`` and a ``note`` saying
so: the JSON then holds ``null`` and the reason, never a made-up number.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

NOT_MODELLED = "not modelled"


@dataclass
class Metric:
    value: object                # float, int, bool, str, list, dict or None (not available)
    unit: str = ""
    description: str = ""
    note: str = ""               # why the value is None, or a caveat

    def as_json(self):
        return {"value": _plain(self.value), "unit": self.unit, "description": self.description,
                **({"note": self.note} if self.note else {})}


@dataclass
class Series:
    x: object
    y: object
    label: str = ""
    style: str = "-"             # matplotlib format string: "-", "o", "--", "k.", ...


@dataclass
class Panel:
    xlabel: str
    ylabel: str
    series: list
    xscale: str = "linear"
    yscale: str = "linear"
    equal_aspect: bool = False
    title: str = ""


@dataclass
class Figure:
    name: str                    # file stem: <procedure>_<name>.png
    title: str
    panels: list
    caption: str = ""


@dataclass
class Result:
    procedure: str
    vehicle: str
    parameters: dict
    metrics: dict = field(default_factory=dict)          # name -> Metric
    channels: dict = field(default_factory=dict)         # name -> (unit, 1-D array), equal lengths
    figures: list = field(default_factory=list)
    tables: dict = field(default_factory=dict)           # title -> (header list, rows list)
    notes: list = field(default_factory=list)
    summary: list = field(default_factory=list)          # metric names for the one-screen summary
    data: dict = field(default_factory=dict)             # raw results for scripts (not written)

    def add(self, name, value, unit="", description="", note="", summary=False):
        self.metrics[name] = Metric(value, unit, description, note)
        if summary:
            self.summary.append(name)
        return value

    def not_modelled(self, name, unit, description, why, summary=False):
        """A metric the model cannot provide (yet): value None and the reason."""
        return self.add(name, None, unit, description, f"{NOT_MODELLED}: {why}", summary)

    def value(self, name):
        return self.metrics[name].value

    def set_channels(self, channels):
        """``channels``: name -> (unit, array); every array must have the same length."""
        n = {len(a) for _, a in channels.values()}
        if len(n) > 1:
            raise ValueError(f"{self.procedure}: channels of different lengths {sorted(n)}")
        self.channels = {k: (u, np.asarray(a, float)) for k, (u, a) in channels.items()}

    def as_json(self):
        return {"procedure": self.procedure, "vehicle": self.vehicle,
                "parameters": _plain(self.parameters),
                "metrics": {k: m.as_json() for k, m in self.metrics.items()},
                "notes": list(self.notes)}


def _plain(v):
    """JSON-safe: numpy scalars and arrays to Python, NaN and infinities to None."""
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_plain(x) for x in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    return v
