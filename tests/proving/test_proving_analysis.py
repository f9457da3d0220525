"""The procedures' evaluation arithmetic on signals whose answer is known in closed form."""
import math

import numpy as np
import pytest
from scipy.signal import StateSpace, lsim

from vehicle_sim.drivers import SineWithDwell
from vehicle_sim.proving import analysis as A


def test_step_response_of_a_first_order_lag_reaches_90_percent_after_tau_ln10_without_overshoot():
    tau, t0 = 0.2, 1.0
    t = np.arange(0.0, 4.0, 1e-3)
    u = (t >= t0).astype(float) * 2.0
    y = np.where(t >= t0, 3.0 * (1 - np.exp(-(t - t0) / tau)), 0.0)
    r = A.step_response(t, u, y, 3.0, 4.0)
    assert r["t50"] == pytest.approx(t0, abs=1e-3)
    assert r["response_time"] == pytest.approx(tau * math.log(10), abs=2e-3)
    assert r["steady"] == pytest.approx(3.0, rel=1e-4)
    assert r["overshoot"] == 0.0
    assert r["peak_time"] is None and r["peak"] is None    # no overshoot, no peak (not a time in the window)


def test_step_response_of_a_second_order_system_overshoots_by_exp_of_minus_zeta_pi_over_sqrt_1_minus_zeta2():
    wn, zeta = 8.0, 0.4
    t = np.arange(0.0, 6.0, 1e-3)
    u = (t >= 1.0).astype(float)
    _, y, _ = lsim(StateSpace([[0, 1], [-wn ** 2, -2 * zeta * wn]], [[0], [wn ** 2]], [[1, 0]], [[0]]), u, t)
    r = A.step_response(t, u, y, 4.0, 6.0)
    wd = wn * math.sqrt(1 - zeta ** 2)
    assert r["overshoot"] == pytest.approx(math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)), abs=1e-3)
    assert r["peak_time"] == pytest.approx(math.pi / wd, abs=2e-3)


def test_frequency_response_of_a_chirp_record_recovers_a_first_order_lag_exactly():
    tau = 0.15
    t = np.arange(0.0, 26.0, 5e-3)
    u = A.chirp(t - 1.0, 0.05, 2.5, 22.0, 0.3)
    _, y, _ = lsim(StateSpace([[-1 / tau]], [[2.0 / tau]], [[1.0]], [[0.0]]), u, t)
    f = np.geomspace(0.1, 2.0, 20)
    H = A.frequency_response(t, u, y, f)
    exact = 2.0 / (1 + 2j * np.pi * f * tau)
    assert np.max(np.abs(H / exact - 1)) < 2e-3
    assert A.gain_at_zero(f, np.abs(H), 0.3) == pytest.approx(2.0, rel=2e-3)


def test_the_swept_sine_starts_and_ends_at_rest():
    t = np.arange(-1.0, 23.0, 1e-3)
    u = A.chirp(t, 0.05, 2.5, 20.0, 1.0)
    assert abs(u[t <= 0]).max() == 0.0 and abs(u[t >= 20.0]).max() == 0.0
    assert abs(u[np.argmin(abs(t - 0.01))]) < 1e-3 and np.abs(u).max() == pytest.approx(1.0, abs=1e-2)


def _swd_signals(direction="left"):
    """The driver's sine-with-dwell steering and a yaw rate built to known values:
    a negative lobe of -20 deg/s peak in the dwell (for left first), then an exponential
    decay from COS with a time constant chosen so that r(COS + 1) = 0.3 peak."""
    drv = SineWithDwell(amplitude=math.radians(100.0), t_start=1.0, direction=direction)
    t = np.arange(0.0, 6.0, 1e-3)
    swa = np.array([drv.steer(x) for x in t])
    sgn = 1.0 if direction == "left" else -1.0
    t_cos = drv.end_time
    peak = -sgn * math.radians(20.0)
    tau = 1.0 / math.log(1 / 0.3)
    r = np.where(t < t_cos, peak * np.clip(np.sin(np.pi * (t - 1.7) / 1.2), 0, 1), peak * np.exp(-(t - t_cos) / tau))
    r = np.where((t > 1.0) & (t < 1.7), sgn * math.radians(8.0) * np.sin(np.pi * (t - 1.0) / 0.7), r)
    return t, swa, r, t_cos, peak, tau


@pytest.mark.parametrize("direction", ["left", "right"])
def test_sine_with_dwell_ratios_are_the_yaw_rate_at_cos_plus_1_and_1p75_s_over_the_second_lobe_peak(direction):
    t, swa, r, t_cos, peak, tau = _swd_signals(direction)
    lat = 0.5 * t ** 2                                  # lateral displacement: known at BOS + 1.07 s
    m = A.sine_with_dwell_metrics(t, swa, r, lat)
    bos = 1.0 + math.asin(math.radians(5.0) / math.radians(100.0)) / (2 * math.pi * 0.7)
    assert m["bos"] == pytest.approx(bos, abs=1e-3)
    assert m["cos"] == pytest.approx(t_cos, abs=2e-3)
    assert m["peak_yaw_rate"] == pytest.approx(peak, rel=1e-4)
    assert m["ratio_1s"] == pytest.approx(0.3, abs=2e-3)
    assert m["ratio_175s"] == pytest.approx(math.exp(-1.75 / tau), abs=2e-3)
    assert m["lateral_displacement"] == pytest.approx(0.5 * (bos + 1.07) ** 2, abs=2e-3)


def test_the_first_peak_yaw_rate_is_the_first_peak_after_the_steering_changes_sign_even_past_cos():
    """S5.2.1's first peak: a car still turning harder when the steering returns to zero
    peaks after COS (taking the yaw rate at COS understated the peak); a dwell lobe with
    two humps peaks at the first (taking the largest overstated it)."""
    t, swa, _, t_cos, peak, _ = _swd_signals("left")
    late = t_cos + 0.3                                     # a lobe still rising at COS
    r = np.where(t > 1.7, peak * np.sin(np.clip(np.pi / 2 * (t - 1.7) / (late - 1.7), 0.0, np.pi)), 0.0)
    assert A.sine_with_dwell_metrics(t, swa, r, 0.0 * t)["peak_yaw_rate"] == pytest.approx(peak, rel=1e-4)
    hump = np.exp(-((t - 2.0) / 0.12) ** 2) + 1.3 * np.exp(-((t - 2.6) / 0.12) ** 2)
    m = A.sine_with_dwell_metrics(t, swa, peak * hump, 0.0 * t)
    assert m["peak_yaw_rate"] == pytest.approx(peak * hump[np.argmin(abs(t - 2.0))], rel=1e-3)


def test_fmvss126_amplitude_series_runs_from_1p5A_by_0p5A_to_6p5A_or_270_deg_but_never_past_300_deg():
    """S7.9.4: the 0.5 A steps go on up to the final amplitude (the greater of 6.5 A and
    270 deg): a series that jumped from 6.5 A = 130 deg straight to 270 deg skipped the
    runs of 140-260 deg, where a car can fail."""
    assert A.fmvss126_amplitudes(20.0) == pytest.approx([10.0 * k for k in range(3, 28)])   # 30, 40, ..., 270
    assert A.fmvss126_amplitudes(24.0) == pytest.approx([36.0 + 12.0 * k for k in range(20)] + [270.0])
    assert A.fmvss126_amplitudes(50.0) == pytest.approx([75, 100, 125, 150, 175, 200, 225, 250, 275, 300])
    assert A.fmvss126_amplitudes(44.0)[-1] == pytest.approx(286.0)        # 6.5 A between 270 and 300


def test_regression_angle_at_0p3g_of_a_linear_ramp_is_its_slope_times_0p3g():
    ay = np.linspace(0, 6.0, 200)
    swa = 0.02 * ay + 0.001
    assert A.regression_angle_at(ay, swa, 0.3 * A.G, 0.1 * A.G, 0.375 * A.G) == pytest.approx(0.02 * 0.3 * A.G + 0.001)


def test_stopping_distance_and_mfdd_of_a_constant_deceleration_are_v2_over_2a_and_a():
    v0, a, t0 = 27.0, 8.0, 1.0
    t = np.arange(0.0, 6.0, 1e-3)
    v = np.where(t < t0, v0, np.maximum(v0 - a * (t - t0), 0.0))
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    d, tt = A.stopping_distance(t, s, v, t0)
    assert d == pytest.approx(v0 ** 2 / (2 * a), rel=1e-3)
    assert tt == pytest.approx(v0 / a, abs=2e-3)
    assert A.mean_fully_developed_deceleration(t, s, v, v0) == pytest.approx(a, rel=1e-3)


def test_fit_line_uses_only_the_stated_range():
    x = np.array([0.0, 1.0, 2.0, 3.0, 10.0])
    y = np.array([0.0, 2.0, 4.0, 6.0, 100.0])
    assert A.fit_line(x, y, 0.0, 3.0)[:2] == pytest.approx((2.0, 0.0))


def test_the_yaw_rate_peak_frequency_is_the_resonance_and_none_without_one():
    """A gain that only falls from the lowest frequency on has no resonance: its 'peak'
    at the band's first frequency was reported as a peak frequency."""
    from vehicle_sim.proving.result import Result
    from vehicle_sim.proving.transient import _frequency_metrics

    f = np.geomspace(0.1, 2.0, 40)
    s = 2j * np.pi * f
    for H, peak in ((1.0 / (1 + 0.2 * s), None),
                    (1.0 / (1 + 2 * 0.3 * s / 6.0 + (s / 6.0) ** 2), 6.0 * math.sqrt(1 - 2 * 0.3 ** 2) / (2 * math.pi))):
        res = Result("iso7401", "test", {})
        _frequency_metrics(res, f, H, H, 0.3)
        got = res.value("yaw_rate_peak_frequency_hz")
        if peak is None:
            assert got is None and "no peak" in res.metrics["yaw_rate_peak_frequency_hz"].note
        else:
            assert got == pytest.approx(peak, rel=0.05)            # the grid's spacing: 8 % per step


def test_the_swept_sines_peak_frequency_is_searched_between_grid_points():
    """With the estimate at any frequency (the swept sine's), the peak of a resonance lies
    within 0.2 % of the exact one on a grid 8 % apart; without it (a continuous sine's
    frequencies), it is the grid's own frequency."""
    from vehicle_sim.proving.result import Result
    from vehicle_sim.proving.transient import _frequency_metrics

    f = np.geomspace(0.1, 2.0, 36)
    for zeta, wn in ((0.3, 6.0), (0.25, 7.0), (0.5, 4.0)):
        def H(fs):
            s = 2j * np.pi * np.asarray(fs)
            return 1.0 / (1 + 2 * zeta * s / wn + (s / wn) ** 2)
        peak = wn * math.sqrt(1 - 2 * zeta ** 2) / (2 * math.pi)
        coarse, fine = Result("iso7401", "test", {}), Result("iso7401", "test", {})
        _frequency_metrics(coarse, f, H(f), H(f), 0.3)
        _frequency_metrics(fine, f, H(f), H(f), 0.3, refine=H)
        assert coarse.value("yaw_rate_peak_frequency_hz") in f
        assert abs(coarse.value("yaw_rate_peak_frequency_hz") / peak - 1) > 3e-3    # the grid misses it
        assert fine.value("yaw_rate_peak_frequency_hz") == pytest.approx(peak, rel=2e-3)
        exact_ratio = abs(H([peak])[0]) / fine.value("yaw_rate_gain_0hz")
        assert fine.value("yaw_rate_peak_ratio") == pytest.approx(exact_ratio, rel=1e-5)
        assert coarse.value("yaw_rate_peak_ratio") < fine.value("yaw_rate_peak_ratio")


def test_the_frequency_response_of_a_held_input_leaves_out_no_hold_delay():
    """A first-order lag driven by a swept sine held every 10 ms (as the procedures'
    commands are), its response exact at the samples: with ``hold`` the estimate is the
    lag's own H within 0.1 deg and 0.2 %; the trapezoid rule on the held samples reads
    the hold's T/2 delay as lag (1.8 deg at 1 Hz)."""
    T, tau = 0.01, 0.1
    t = np.arange(0.0, 25.0 + 1e-9, T)
    c = A.chirp(t - 1.0, 0.05, 2.5, 20.0, 1.0)          # c[k] held over [t_k, t_k+1)
    a = math.exp(-T / tau)
    y = np.zeros_like(t)
    for k in range(1, len(t)):
        y[k] = a * y[k - 1] + (1 - a) * c[k - 1]
    f = np.array([0.2, 0.5, 1.0, 2.0])
    exact = 1 / (1 + 2j * np.pi * f * tau)
    H = A.frequency_response(t, c, y, f, hold=T)
    assert np.max(np.abs(np.angle(H / exact, deg=True))) < 0.1
    assert np.max(np.abs(np.abs(H / exact) - 1)) < 2e-3
    lag = np.angle(A.frequency_response(t, c, y, f) / exact, deg=True)
    assert lag[2] == pytest.approx(-360 * 1.0 * T / 2, abs=0.05)


@pytest.mark.parametrize("f", [0.1, 0.3, 1.0, 2.0])
def test_a_continuous_sine_gives_the_transfer_function_of_a_held_first_order_lag(f):
    """ISO 7401's continuous sine (``sine_response``): a first-order lag driven by a sine
    held every 10 ms, its response exact at the samples, 3 whole cycles after 4 of
    settling (e^-40 of the transient left).

    Between the samples the record is a discrete system, y_k = a y_k-1 + (1 - a) c_k-1:
    without ``hold`` the estimate is its transfer function (1 - a) z^-1 / (1 - a z^-1)
    at z = exp(i w T) to 1e-9, whatever the window's alignment with the samples (at
    0.3 Hz a cycle is 333.3 samples); harmonics (the 2nd and 3rd, the order the fit
    takes) and a drift added to the response leave it so. With ``hold`` it is the
    continuous lag's own H within 0.2 % and 0.1 deg (as ``frequency_response``: the rest
    is the hold's images aliased back)."""
    T, tau = 0.01, 0.1
    t = np.arange(0.0, 7.0 / f + 1.0, T)
    c = 0.4 * np.sin(2 * np.pi * f * t) + 0.1            # c[k] held over [t_k, t_k+1)
    a = math.exp(-T / tau)
    y = np.zeros_like(t)
    for k in range(1, len(t)):
        y[k] = a * y[k - 1] + (1 - a) * c[k - 1]
    t0, t1 = 4.0 / f, 7.0 / f
    z1 = np.exp(-2j * np.pi * f * T)
    discrete = (1 - a) * z1 / (1 - a * z1)
    assert abs(A.sine_response(t, c, y, f, t0, t1) / discrete - 1) < 1e-9
    y2 = y + 0.05 * np.sin(4 * np.pi * f * t + 0.3) + 0.02 * np.cos(6 * np.pi * f * t) + 0.002 * t
    assert abs(A.sine_response(t, c, y2, f, t0, t1) / discrete - 1) < 1e-9
    exact = 1 / (1 + 2j * np.pi * f * tau)
    H = A.sine_response(t, c, y, f, t0, t1, hold=T)
    assert abs(abs(H / exact) - 1) < 2e-3 and abs(np.angle(H / exact, deg=True)) < 0.1
    with pytest.raises(ValueError, match="samples"):
        A.sine_response(t, c, y, f, t0, t0 + 0.05)


def test_harmonic_distortion_is_the_harmonics_rms_over_the_fundamental():
    """A response of 1.2 at f with 0.1 at 2 f and 0.05 at 3 f (and an offset and a drift,
    which the fit takes apart): (0.1^2 + 0.05^2)^(1/2) / 1.2 to 1e-9, over 3 cycles at
    0.3 Hz (333.3 samples each); a pure sinusoid: 0."""
    f, T = 0.3, 0.01
    t = np.arange(0.0, 12.0, T)
    w = 2 * np.pi * f
    y = 1.2 * np.sin(w * t + 0.4) + 0.1 * np.sin(2 * w * t) + 0.05 * np.cos(3 * w * t - 1.0) + 0.3 + 0.01 * t
    assert A.harmonic_distortion(t, y, f, 1.0, 1.0 + 3 / f) == pytest.approx(math.hypot(0.1, 0.05) / 1.2, abs=1e-9)
    assert A.harmonic_distortion(t, np.cos(w * t), f, 1.0, 1.0 + 3 / f) < 1e-12


def test_a_held_input_reaches_a_level_at_the_sample_it_jumps_at():
    t = np.arange(0.0, 0.1, 0.01)
    u = np.floor(t / 0.01 + 1e-9) * 0.1                  # 0, 0.1, ... from each sample on
    assert A.crossing_time(t, u, 0.45, held=True) == pytest.approx(0.05)
    assert A.crossing_time(t, u, 0.45) == pytest.approx(0.045)


def test_drive_records_each_command_at_the_sample_it_is_held_from():
    """A steering step commanded at the sample of t = 0.05 s shows at that sample (the
    value held from it on), not one period later; the car's state there is still the
    one before it."""
    from vehicle_sim.drivers import Command
    from vehicle_sim.proving.backend import InProcess, Recorder, drive

    bk = InProcess("paper_double_wishbone")
    bk.reset(speed=10.0, gear=2)
    rec = Recorder()
    drive(bk, lambda s: Command(0.0, 0.0, 0.0, 2, 0.1 if s["t"] > 0.045 else 0.0), 0.1, record=rec,
          record_first=True)
    t, swa = rec.array("t"), rec.array("swa")
    assert t[0] == 0.0 and len(t) == 11
    assert list(swa[t < 0.045]) == [0.0] * 5 and list(swa[t > 0.045]) == [0.1] * 6
    assert abs(rec.array("yaw_rate")[5]) < 1e-6 < abs(rec.array("yaw_rate")[6])


def test_the_12_pole_phaseless_filter_has_the_butterworth_gain_squared_and_no_phase():
    """FMVSS 126's yaw-rate filter: a 6th-order Butterworth run forward and backward, so a
    steady sine comes out scaled by the digital Butterworth's gain squared,
    1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^12), and not shifted (closed form;
    compared away from the record's ends, where the passes start)."""
    t = np.arange(0.0, 20.0, 0.01)
    mid = (t > 5.0) & (t < 15.0)
    for f, fc in ((0.7, 6.0), (5.0, 6.0), (6.0, 6.0), (9.0, 6.0)):
        y = np.sin(2 * np.pi * f * t + 0.3)
        out = A.phaseless_lowpass(t, y, fc)
        fs = 100.0
        gain = 1.0 / (1.0 + (np.tan(np.pi * f / fs) / np.tan(np.pi * fc / fs)) ** 12)
        assert np.max(np.abs(out[mid] - gain * y[mid])) < 1e-6, (f, fc)
    with pytest.raises(ValueError, match="cutoff_hz: 60.0: expected between 0 and the Nyquist frequency 50 Hz"):
        A.phaseless_lowpass(t, t, 60.0)
    with pytest.raises(ValueError, match="uniformly spaced"):
        A.phaseless_lowpass(np.array([0.0, 0.01, 0.03]), np.zeros(3), 6.0)
