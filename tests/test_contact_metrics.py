"""The contact-task force metrics (issue 13, deliverable 5) on signals whose answers are known analytically."""
import numpy as np
import pytest

from heavyarm.diagrams.run import contact_metrics as cm

DT = 1e-3
TAU = 0.2
F_SET = 2000.0


def first_order(t, tau=TAU, F=F_SET):
    return F * (1.0 - np.exp(-t / tau))


def second_order(t, zeta, wn=20.0, F=F_SET):
    wd = wn * np.sqrt(1 - zeta ** 2)
    return F * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta ** 2) * np.sin(wd * t)))


def test_rise_and_settling_of_a_first_order_response():
    """F (1 - exp(-t/tau)) crosses 10 % at tau ln(10/9) and 90 % at tau ln 10: rise = tau ln 9; it enters
    the 5 % band at tau ln 20 and stays.  Catches a rise taken from t = 0 (tau ln 10) or a 2 % band."""
    t = np.arange(0.0, 3.0, DT)
    F = first_order(t)
    assert cm.rise_time(t, F, F_SET) == pytest.approx(TAU * np.log(9.0), abs=1e-5)
    assert cm.force_settling_time(t, F, F_SET) == pytest.approx(TAU * np.log(20.0), abs=DT)
    assert cm.overshoot(F, F_SET) == 0.0
    assert cm.rise_time(t, 0.5 * F, F_SET) == float("inf")          # never reaches 90 %
    assert cm.force_settling_time(t, 0.9 * F, F_SET) == float("inf")  # ends outside the band


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.7])
def test_overshoot_of_a_second_order_response(zeta):
    """An underdamped second-order step response overshoots by exp(-zeta pi / sqrt(1 - zeta^2))."""
    t = np.arange(0.0, 3.0, DT)
    expected = 100 * np.exp(-zeta * np.pi / np.sqrt(1 - zeta ** 2))
    assert cm.overshoot(second_order(t, zeta), F_SET) == pytest.approx(expected, rel=1e-3)


def test_settling_of_a_second_order_response_against_its_envelope():
    """zeta = 0.2, wn = 20: the last exit from the 5 % band lies before the envelope
    exp(-zeta wn t) / sqrt(1 - zeta^2) falls to 5 %, and within one half period of it."""
    zeta, wn = 0.2, 20.0
    t = np.arange(0.0, 3.0, DT)
    ts = cm.force_settling_time(t, second_order(t, zeta, wn), F_SET)
    envelope = -np.log(0.05 * np.sqrt(1 - zeta ** 2)) / (zeta * wn)
    half_period = np.pi / (wn * np.sqrt(1 - zeta ** 2))
    assert envelope - half_period < ts <= envelope


def test_two_gaps_are_two_losses_of_known_total_time():
    """A contact force with gaps [1.0, 1.3) and [2.0, 2.05): two losses of 0.35 s together; none
    without the gaps; a gap at the very start counts too."""
    t = np.arange(0.0, 3.0, DT)
    F = np.full_like(t, F_SET)
    F[(t >= 1.0 - 1e-9) & (t < 1.3 - 1e-9)] = 0.0
    F[(t >= 2.0 - 1e-9) & (t < 2.05 - 1e-9)] = 0.5          # below TOUCH_FORCE: off the bed
    n, lost = cm.contact_losses(t, F)
    assert n == 2 and lost == pytest.approx(0.35, abs=1e-9)
    assert cm.contact_losses(t, np.full_like(t, 5.0)) == (0, 0.0)
    G = F.copy()
    G[t < 0.1 - 1e-9] = 0.0
    assert cm.contact_losses(t, G)[0] == 3


def test_impact_peak_is_the_largest_force_in_the_window_after_the_first_touch():
    """A 6 kN spike 50 ms after the touch at 1 s counts; one at 1.2 s (outside 0.1 s) does not."""
    assert cm.IMPACT_WINDOW == 0.1
    t = np.arange(0.0, 3.0, DT)
    F = np.where(t >= 1.0, 1000.0, 0.0)
    F[np.argmin(abs(t - 1.05))] = 6000.0
    F[np.argmin(abs(t - 1.2))] = 9000.0
    t0, peak = cm.impact_peak(t, F)
    assert t0 == pytest.approx(1.0, abs=DT) and peak == 6000.0
    assert cm.impact_peak(t, 0 * F) == (float("inf"), 0.0)


def test_xy_drift_of_a_circle_is_its_diameter():
    """A tool going round a circle of radius r that starts on it drifts at most 2 r from the start."""
    a = np.linspace(0, 2 * np.pi, 1001)
    xy = np.c_[5 + 0.01 * np.cos(a), 3 + 0.01 * np.sin(a)]
    assert cm.xy_drift(xy) == pytest.approx(0.02, rel=1e-6)


def synthetic_place(F_true, xy_rate=0.0, bias=0.0, ramp_down=0.0):
    """A RunResult of a place run built from known signals: approach 0-1 s, descend 1-2 s, ramp 2-3 s,
    hold 3-6 s, lift-off 6-7 s; tau a 10 Hz sine of amplitude 100 on one actuator during contact."""
    from heavyarm.diagrams.run.result import RunResult
    t = np.arange(0.0, 7.0, DT)
    phase = np.select([t < 1, t < 2, t < 3, t < 6], [0, 1, 2, 3], 4).astype(float)
    F_set = np.where(phase == 2, F_SET * (t - 2.0), np.where(phase == 3, F_SET, 0.0))
    if ramp_down:       # the set point back to 0 over the hold's last ramp_down seconds
        F_set = np.where((phase == 3) & (t > 6.0 - ramp_down), F_SET * (6.0 - t) / ramp_down, F_set)
    F = F_true(t)
    F_est = F + bias
    pen = np.where(F > 0, F / 2e7, 0.0)
    tau = np.zeros((len(t), 6))
    tau[:, 2] = np.where((phase == 2) | (phase == 3), 100 * np.sin(2 * np.pi * 10 * t), 0.0)
    state = np.zeros((len(t), 12))
    x_r = np.zeros((len(t), 6))
    x_r[:, 2] = 0.98
    contact = np.c_[F, F_est, F_set, pen, phase]
    x_tool = np.c_[10.0 + xy_rate * np.clip(t - 2, 0, 4), np.full_like(t, 5.0), np.full_like(t, 1.0)]
    signals = {"contact": contact, "tau": tau, "state": state, "x_tool": x_tool, "x_r": x_r,
               "F_contact": np.c_[0 * F, 0 * F, F]}
    columns = {"contact": ("F_true", "F_est", "F_set", "penetration", "phase"), "tau": tuple(f"q{i}" for i in range(1, 7)),
               "x_tool": ("x", "y", "z"), "F_contact": ("x", "y", "z"),
               "x_r": ("x", "y", "z", "theta_x", "theta_a", "sigma")}
    units = {"contact": ("N", "N", "N", "m", "1"), "tau": ("N",) * 6, "x_tool": ("m",) * 3, "F_contact": ("N",) * 3}
    return RunResult("place", "ipsmc", t, signals, columns, units, np.full(6, 1e6))


def test_contact_metrics_of_a_synthetic_run():
    """A first-order force response starting at the contact detection (2 s) with a gap in the hold: each
    metric from its definition (rise tau ln 9 from 2 s, settling after the gap ends, steady-state max
    error F_SET in the gap, drift = rate x 4 s, TV of the 10 Hz sine = 4 A f)."""
    def F_true(t):
        F = np.where(t >= 2.0, first_order(np.clip(t - 2.0, 0, None)), 0.0)
        F[(t >= 4.0) & (t < 4.1)] = 0.0
        return np.where(t >= 6.0, 0.0, F)
    r = synthetic_place(F_true, xy_rate=0.002, bias=40.0)
    m = cm.contact_metrics(r)
    assert m.touched and m.t_touch == pytest.approx(2.0 + DT, abs=2 * DT)
    assert m.t_contact == pytest.approx(2.0, abs=DT) and m.t_lift == pytest.approx(6.0, abs=DT)
    assert m.F_hold == F_SET
    assert m.rise_time == pytest.approx(TAU * np.log(9), abs=2 * DT)
    assert m.settling_time == pytest.approx(4.1 - 2.0, abs=2 * DT)
    assert m.losses == 1 and m.loss_time == pytest.approx(0.1, abs=2 * DT)
    assert m.first_loss == pytest.approx(4.0 - 2.0, abs=2 * DT)      # the gap at 4 s, 2 s after the touch
    assert m.z_error_end == pytest.approx(1.0 - 0.98)                 # tool z 1.0 against the plan's 0.98
    assert m.ss_error_max == pytest.approx(F_SET, rel=1e-6)
    assert m.estimate_bias == pytest.approx(40.0)
    assert m.xy_drift == pytest.approx(0.008, abs=1e-5)
    assert m.tv_per_s == pytest.approx(4 * 100 * 10, rel=5e-3)
    assert m.hf_share == pytest.approx(1 / 6, rel=0.02)    # one of six actuators, all above 5 Hz
    assert m.penetration_max == pytest.approx(F_SET / 2e7, rel=1e-3)
    assert cm.ContactMetrics.from_dict(m.to_dict()) == m


def test_contact_metrics_without_contact_detection_are_none():
    """A run that never touches has no window: the window's metrics are None, the peak 0."""
    r = synthetic_place(lambda t: 0 * t)
    r.signals["contact"][:, 4] = np.minimum(r.signals["contact"][:, 4], 1.0)
    m = cm.contact_metrics(r)
    assert not m.touched and m.impact_peak == 0.0 and m.rise_time is None and m.losses is None
    assert m.ss_error_rms is None and m.F_hold is None


def test_a_ramp_down_at_the_end_of_the_hold_is_not_an_unsettled_force():
    """With the set point ramped back to 0 over the hold's last second, and the force following it (and off
    the bed 50 ms early, where the set point asks for 5 %), the settling time and steady-state error are
    those of the plateau before it (as without the ramp), and leaving the bed there is no loss."""
    def F_true(t):
        F = np.where(t >= 2.0, first_order(np.clip(t - 2.0, 0, None)), 0.0)
        F = np.where(t > 5.0, np.maximum(F_SET * (5.95 - t) / 0.95, 0.0), F)   # off the bed 50 ms early
        return np.where(t >= 6.0, 0.0, F)
    m = cm.contact_metrics(synthetic_place(F_true, ramp_down=1.0))
    assert m.F_hold == F_SET
    assert m.settling_time == pytest.approx(TAU * np.log(20.0), abs=2 * DT)
    assert m.ss_error_max == pytest.approx(F_SET * np.exp(-1.0 / TAU), rel=0.01, abs=1e-6)
    assert m.losses == 0                # off the bed where the set point asks below 10 %: that is lifting off
