"""ISO 7401 lateral transient response: step steer and frequency response.

Step steer: straight at ``speed_kmh`` (PI speed control), then the steering wheel ramps
in ``ramp_time`` s to the amplitude that gives ``target_ay`` in the steady state (found
by one linear correction of a first run) and is held, the throttle frozen (ISO 7401
5.3.2). Times are taken from the instant the steering reaches 50 % of its final angle;
response time: to 90 % of the steady response; peak response time: to its peak
(none, and an overshoot of 0, for a response that does not exceed its steady value
before the steady window: the metric is then None with a note); overshoot:
(peak - steady) / steady; steady state: the mean over ``steady_window`` after the step.

Frequency response, at constant speed, with an input of amplitude ``sweep_fraction``
of the step amplitude, by one of two methods (``frequency_method``):

* ``sweep`` (the default): a logarithmic swept sine of the steering wheel (``f0`` ..
  ``f1`` Hz over ``sweep_time`` s, starting and ending at rest); H(f) = Y(f) / U(f) of
  the whole record (``analysis.frequency_response``), on the grid ``frequencies``.
* ``sine``: ISO 7401's continuous sinusoidal input, one run per frequency of
  ``sine_frequencies``: the sine fades in over its first cycle, settles for
  ``sine_settle_cycles`` cycles, and H(f) is the ratio of the fundamentals of response
  and steering over the next ``sine_cycles`` whole cycles, with each response's
  harmonic distortion (how far from linear the car is at that amplitude and frequency;
  its largest values are metrics), both from one fit (``analysis.sine_responses``).
  Slower (about 6 / f s of driving per frequency) but each point is a steady state: no
  assumption of linearity across frequencies, as the sweep's ratio of transforms makes.

The yaw-rate gain at 0 Hz is the low-frequency limit of the gain curve
(``analysis.gain_at_zero``, fitted up to ``gain_fit_max_hz``); peak ratio: the largest
gain over it; phase lag at 1 Hz (interpolated between the frequencies analysed).
"""
from __future__ import annotations

import math

import numpy as np

from ..drivers import Command, SpeedController, StepSteer
from . import suspension as K
from .analysis import chirp, frequency_response, gain_at_zero, sine_responses, step_response
from .backend import Progress, Recorder, default_backend, drive, driver_controller, resolve_vehicle
from .result import Figure, Panel, Result, Series
from .steady import gear_for_speed

DEG = 180.0 / math.pi
#: points of the swept sine's H evaluated between the grid's neighbours of its peak gain
REFINE_POINTS = 81
CHANNELS = ["run", "t", "swa", "yaw_rate", "ay", "speed", "sideslip", "roll", "throttle"]


def step_run(backend, speed, amplitude, *, t_step=1.0, ramp_time=0.1, hold=4.0, gear=None, record=None):
    v = backend.vehicle
    gear = gear or gear_for_speed(v, speed)
    drv = StepSteer(speed=speed, amplitude=amplitude, t_step=t_step, ramp_time=ramp_time, gear=gear)
    backend.reset(speed=speed, gear=gear)
    rec = Recorder()

    def both(s):
        rec(s)
        if record is not None:
            record(s)

    drive(backend, driver_controller(drv), t_step + ramp_time + hold, record=both, record_first=True)
    return rec


def sweep_run(backend, speed, amplitude, *, f0=0.05, f1=2.5, sweep_time=20.0, lead=1.0, tail=3.0, gear=None,
              record=None):
    v = backend.vehicle
    gear = gear or gear_for_speed(v, speed)
    ctl = SpeedController(kp=0.5, ki=0.3, feedforward_throttle=0.15)
    backend.reset(speed=speed, gear=gear)
    rec = Recorder()

    def controller(s):
        thr, brk = ctl(speed, s.obs.speed, s.obs.t)
        swa = float(chirp(np.array([s.obs.t - lead]), f0, f1, sweep_time, amplitude)[0])
        return Command(thr, brk, 0.0, gear, swa)

    def both(s):
        rec(s)
        if record is not None:
            record(s)

    drive(backend, controller, lead + sweep_time + tail, record=both, record_first=True)
    return rec


def sine_run(backend, speed, amplitude, f, *, lead=1.0, settle_cycles=2, cycles=3, gear=None, record=None):
    """A continuous sine of the steering wheel at ``f`` Hz from ``lead`` s on, faded in
    over its first cycle (half-cosine window), at ``speed``: (the record, the analysis
    window (t0, t1): ``cycles`` whole cycles after ``settle_cycles`` more)."""
    v = backend.vehicle
    gear = gear or gear_for_speed(v, speed)
    ctl = SpeedController(kp=0.5, ki=0.3, feedforward_throttle=0.15)
    backend.reset(speed=speed, gear=gear)
    rec = Recorder()
    w = 2 * math.pi * f

    def controller(s):
        thr, brk = ctl(speed, s.obs.speed, s.obs.t)
        tau = s.obs.t - lead
        fade = 0.5 * (1 - math.cos(math.pi * min(max(f * tau, 0.0), 1.0)))
        return Command(thr, brk, 0.0, gear, amplitude * fade * math.sin(w * tau) if tau > 0 else 0.0)

    def both(s):
        rec(s)
        if record is not None:
            record(s)

    t0 = lead + (1 + settle_cycles) / f
    t1 = t0 + cycles / f
    drive(backend, controller, t1 + 2 * backend.period, record=both, record_first=True)
    return rec, (t0, t1)


FREQUENCY_METHODS = ("sweep", "sine")


def _check_sine(freqs, cycles, settle_cycles, f_fit, period):
    if freqs.size == 0 or not np.all(np.isfinite(freqs)) or np.any(freqs <= 0):
        raise ValueError(f"sine_frequencies: {freqs.tolist()!r}: expected positive frequencies (Hz)")
    if np.unique(freqs).size != freqs.size:
        raise ValueError(f"sine_frequencies: {freqs.tolist()!r}: a frequency is listed twice")
    if freqs.max() > 0.1 / period:
        raise ValueError(f"sine_frequencies: {freqs.max():g} Hz: at most {0.1 / period:g} Hz "
                         f"(10 control periods of {period:g} s per cycle)")
    if int((freqs <= f_fit).sum()) < 2:
        raise ValueError(f"sine_frequencies: {freqs.tolist()!r}: at least two at or below gain_fit_max_hz = "
                         f"{f_fit:g} Hz are needed for the 0 Hz gain")
    for name, n, lo in (("sine_cycles", cycles, 1), ("sine_settle_cycles", settle_cycles, 0)):
        if isinstance(n, bool) or not isinstance(n, int) or n < lo:
            raise ValueError(f"{name}: {n!r}: expected a whole number >= {lo}")


#: the parameters of one frequency-response method, which the other does not use
METHOD_PARAMS = {"sweep": ("f0", "f1", "sweep_time", "frequencies"),
                 "sine": ("sine_frequencies", "sine_cycles", "sine_settle_cycles")}


def _check_method_params(method, given):
    """A ValueError for a parameter of the other method set away from its default: it
    would be ignored without a word."""
    import inspect

    defaults = inspect.signature(iso7401).parameters
    for other, names in METHOD_PARAMS.items():
        for name in names if other != method else ():
            d = defaults[name].default
            v = given[name]
            if (d is None) != (v is None) or (v is not None and not np.array_equal(np.asarray(v, float),
                                                                                np.asarray(d, float))):
                raise ValueError(f"{name}: {v!r}: a parameter of frequency_method={other}, not of this run's "
                                 f"{method}")


def iso7401(vehicle, *, speed_kmh=80.0, target_ay=4.0, ramp_time=0.1, hold=4.0, steady_window=(2.5, 3.5),
            direction="left", f0=0.05, f1=2.5, sweep_time=20.0, sweep_fraction=0.5, frequencies=None,
            gain_fit_max_hz=0.3, frequency_method="sweep", sine_frequencies=(0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0),
            sine_cycles=3, sine_settle_cycles=2, backend=None, progress=None) -> Result:
    """ISO 7401 step steer and frequency response (swept sine or continuous sine) at ``speed_kmh``."""
    if direction not in ("left", "right"):
        raise ValueError(f"direction: {direction!r}: expected left | right")
    if frequency_method not in FREQUENCY_METHODS:
        raise ValueError(f"frequency_method: {frequency_method!r}: expected {' | '.join(FREQUENCY_METHODS)}")
    sine = frequency_method == "sine"
    _check_method_params(frequency_method, dict(f0=f0, f1=f1, sweep_time=sweep_time, frequencies=frequencies,
                                                 sine_frequencies=sine_frequencies, sine_cycles=sine_cycles,
                                                 sine_settle_cycles=sine_settle_cycles))
    v = resolve_vehicle(vehicle)
    if sine:
        freqs = np.sort(np.asarray(sine_frequencies, float))
    else:
        freqs = np.geomspace(0.1, min(2.0, f1 * 0.8), 36) if frequencies is None else np.asarray(frequencies, float)
    params = dict(speed_kmh=speed_kmh, target_ay=target_ay, ramp_time=ramp_time, hold=hold,
                  steady_window=list(steady_window), direction=direction, sweep_fraction=sweep_fraction,
                  gain_fit_max_hz=gain_fit_max_hz, frequency_method=frequency_method)
    params.update(dict(sine_frequencies=freqs.tolist(), sine_cycles=sine_cycles, sine_settle_cycles=sine_settle_cycles)
                  if sine else dict(f0=f0, f1=f1, sweep_time=sweep_time))
    res = Result("iso7401", v.name, params)
    bk = default_backend(v, backend)
    if sine:
        _check_sine(freqs, sine_cycles, sine_settle_cycles, gain_fit_max_hz, bk.period)
    prog = Progress(progress, 2.0 + (len(freqs) if sine else 1.0))
    speed = speed_kmh / 3.6
    sign = 1.0 if direction == "left" else -1.0
    t_step = 1.0
    win = (t_step + steady_window[0], t_step + steady_window[1])
    # amplitude: Ackermann guess, then one linear correction
    amp = sign * K.steering_ratio(v) * v.wheelbase * target_ay / speed ** 2
    rec = step_run(bk, speed, amp, t_step=t_step, ramp_time=ramp_time, hold=hold)
    t, ay = rec.array("t"), rec.array("ay")
    ay_ss = float(np.mean(ay[(t >= win[0]) & (t <= win[1])]))
    amp *= target_ay / abs(ay_ss)
    prog(f"step steer: amplitude {abs(amp) * DEG:.1f} deg for {target_ay:g} m/s^2", 1.0)
    out = Recorder()
    rec = step_run(bk, speed, amp, t_step=t_step, ramp_time=ramp_time, hold=hold,
                   record=lambda s: out(s, run=0))
    t = rec.array("t")
    sw, r, ay = rec.array("swa"), rec.array("yaw_rate"), rec.array("ay")
    yr = step_response(t, sw, r, *win, held=True)        # the steering: a hold (backend.drive)
    ya = step_response(t, sw, ay, *win, held=True)
    prog("step steer evaluated", 1.0)
    res.add("step_amplitude_deg", abs(amp) * DEG, "deg", f"steering-wheel step for {target_ay:g} m/s^2 steady")
    res.add("yaw_rate_response_time_s", yr["response_time"], "s", "yaw rate: from 50 % steer to 90 % of steady",
            summary=True)
    no_peak = "no peak: the response does not overshoot its steady value"
    res.add("yaw_rate_peak_response_time_s", yr["peak_time"], "s", "yaw rate: from 50 % steer to its peak",
            "" if yr["peak"] is not None else no_peak, summary=True)
    res.add("yaw_rate_overshoot", yr["overshoot"], "1", "yaw rate: (peak - steady) / steady", summary=True)
    res.add("lateral_acceleration_response_time_s", ya["response_time"], "s",
            "lateral acceleration: from 50 % steer to 90 % of steady")
    res.add("lateral_acceleration_peak_response_time_s", ya["peak_time"], "s",
            "lateral acceleration: from 50 % steer to its peak", "" if ya["peak"] is not None else no_peak)
    res.add("lateral_acceleration_overshoot", ya["overshoot"], "1", "lateral acceleration: (peak - steady) / steady")
    res.add("yaw_rate_gain_steady", yr["steady"] / amp, "1/s",
            "steady yaw rate per rad of steering-wheel angle, step steer")
    res.add("steady_lateral_acceleration", abs(ya["steady"]), "m/s^2", "steady lateral acceleration, step steer")
    # frequency response
    a_sw = abs(amp) * sweep_fraction
    if sine:
        Hr, Ha = np.empty(len(freqs), complex), np.empty(len(freqs), complex)
        dist = np.empty((2, len(freqs)))
        for i, f in enumerate(freqs):
            rec, (t0, t1) = sine_run(bk, speed, sign * a_sw, float(f), settle_cycles=sine_settle_cycles,
                                     cycles=sine_cycles, record=lambda s, i=i: out(s, run=1 + i))
            (Hr[i], Ha[i]), dist[:, i] = sine_responses(rec.array("t"), rec.array("swa"),
                                                       (rec.array("yaw_rate"), rec.array("ay")), f, t0, t1,
                                                       hold=bk.period)
            prog(f"continuous sine at {f:g} Hz evaluated", 1.0)
        runs = f"0 step steer, 1..{len(freqs)} continuous sine at " + ", ".join(f"{f:g}" for f in freqs) + " Hz"
        refine = None             # a sine's H is known at its own frequency only
    else:
        rec = sweep_run(bk, speed, sign * a_sw, f0=f0, f1=f1, sweep_time=sweep_time,
                        record=lambda s: out(s, run=1))
        t, sw = rec.array("t"), rec.array("swa")
        yaw_rate = rec.array("yaw_rate")
        Hr = frequency_response(t, sw, yaw_rate, freqs, hold=bk.period)
        Ha = frequency_response(t, sw, rec.array("ay"), freqs, hold=bk.period)
        prog("swept sine evaluated", 1.0)
        runs = "0 step steer, 1 swept sine"
        dist = None

        def refine(f):
            return frequency_response(t, sw, yaw_rate, f, hold=bk.period)
    _frequency_metrics(res, freqs, Hr, Ha, gain_fit_max_hz, every=1 if sine else 4, distortion=dist,
                       refine=refine)
    res.set_channels(out.channels(CHANNELS, {"run": runs}))
    _figures(res, out, freqs, Hr, Ha, yr, ya, t_step, "continuous sine" if sine else "swept sine")
    return res


def _frequency_metrics(res, freqs, Hr, Ha, f_fit, every=4, distortion=None, refine=None):
    """The frequency-response metrics and table; ``refine(f) -> H_yaw_rate(f)`` (the swept
    sine's estimate at any frequency) places the gain's peak between grid points."""
    gr, ga = np.abs(Hr), np.abs(Ha)
    g0 = gain_at_zero(freqs, gr, f_fit)
    res.add("yaw_rate_gain_0hz", g0, "1/s", "yaw-rate gain at 0 Hz ((rad/s) per rad of steering-wheel angle)",
            summary=True)
    k = int(np.argmax(gr))
    f_peak, g_peak = float(freqs[k]), float(gr[k])
    if refine is not None and 0 < k < len(freqs) - 1:
        # the swept sine's H holds at any frequency: the peak between the grid's neighbours
        # of its largest gain, to 0.2 % of frequency instead of the grid's spacing
        fine = np.geomspace(freqs[k - 1], freqs[k + 1], REFINE_POINTS)
        g_fine = np.abs(refine(fine))
        j = int(np.argmax(g_fine))
        if g_fine[j] > g_peak:
            f_peak, g_peak = float(fine[j]), float(g_fine[j])
    res.add("yaw_rate_peak_ratio", g_peak / g0, "1", "largest yaw-rate gain over the 0 Hz gain")
    # k = 0: the gain falls from the lowest frequency on, no resonance in the band
    where = ("the swept sine's estimate searched finely around the grid's largest gain" if refine is not None
             else "the largest of the frequencies analysed")
    res.add("yaw_rate_peak_frequency_hz", f_peak if k else None, "Hz",
            f"frequency of the largest yaw-rate gain ({where})",
            "" if k else f"no peak: the gain is largest at the lowest frequency analysed ({freqs[0]:g} Hz)")
    ph_r = np.unwrap(np.angle(Hr))
    ph_a = np.unwrap(np.angle(Ha))
    res.add("yaw_rate_phase_lag_1hz_deg", float(-np.interp(1.0, freqs, ph_r) * DEG), "deg",
            "yaw rate phase lag behind the steering wheel at 1 Hz", summary=True)
    res.add("lateral_acceleration_gain_0hz", gain_at_zero(freqs, ga, f_fit), "m/s^2/rad",
            "lateral-acceleration gain at 0 Hz per rad of steering-wheel angle")
    res.add("lateral_acceleration_phase_lag_1hz_deg", float(-np.interp(1.0, freqs, ph_a) * DEG), "deg",
            "lateral acceleration phase lag at 1 Hz")
    header = ["f (Hz)", "yaw-rate gain (1/s)", "yaw-rate phase (deg)", "a_y gain (m/s^2/rad)", "a_y phase (deg)"]
    rows = [[f"{f:.3f}", f"{a:.4f}", f"{p * DEG:.1f}", f"{b:.3f}", f"{q * DEG:.1f}"]
            for f, a, p, b, q in zip(freqs[::every], gr[::every], ph_r[::every], ga[::every], ph_a[::every])]
    if distortion is not None:
        # continuous sine: how far each steady state is from a sinusoid (a linear response)
        what = "(|Y2|^2 + |Y3|^2)^(1/2) / |Y1|: the 2nd and 3rd harmonics against the fundamental"
        k_r, k_a = int(np.argmax(distortion[0])), int(np.argmax(distortion[1]))
        res.add("yaw_rate_harmonic_distortion_max", float(distortion[0, k_r]), "1",
                f"largest yaw-rate {what}, at {freqs[k_r]:g} Hz (continuous sine)")
        res.add("lateral_acceleration_harmonic_distortion_max", float(distortion[1, k_a]), "1",
                f"largest lateral-acceleration {what}, at {freqs[k_a]:g} Hz (continuous sine)")
        header += ["yaw-rate distortion", "a_y distortion"]
        rows = [r + [f"{d_r:.4f}", f"{d_a:.4f}"] for r, d_r, d_a in zip(rows, distortion[0], distortion[1])]
    res.tables["Frequency response"] = (header, rows)
    res.data["frequency_response"] = {"f": freqs, "yaw_rate": Hr, "ay": Ha}      # complex H(f)


def _figures(res, out, freqs, Hr, Ha, yr, ya, t_step, method="swept sine"):
    run = out.array("run")
    m = run == 0
    t = out.array("t")[m] - yr["t50"]
    sw = out.array("swa")[m]
    res.figures.append(Figure("step", "ISO 7401 step steer (times from 50 % steer)", [
        Panel("time from 50 % steer (s)", "normalised response", [
            Series(t, sw / np.mean(sw[-50:]), "steering-wheel angle", "k--"),
            Series(t, out.array("yaw_rate")[m] / yr["steady"], "yaw rate"),
            Series(t, out.array("ay")[m] / ya["steady"], "lateral acceleration")])]))
    st = "o-" if method == "continuous sine" else "-"
    res.figures.append(Figure("bode", f"ISO 7401 frequency response ({method})", [
        Panel("frequency (Hz)", "gain (per rad of steering wheel)",
              [Series(freqs, np.abs(Hr), "yaw rate (1/s)", st), Series(freqs, np.abs(Ha) / 10, "a_y / 10 (m/s^2)", st)],
              xscale="log"),
        Panel("frequency (Hz)", "phase (deg)", [Series(freqs, np.unwrap(np.angle(Hr)) * DEG, "yaw rate", st),
                                                 Series(freqs, np.unwrap(np.angle(Ha)) * DEG, "a_y", st)],
              xscale="log")]))
