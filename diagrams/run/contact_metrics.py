"""Force metrics of a contact task (issue 13, deliverable 5): how a controller puts the load down on the
bed and presses it with the set force.

Plain numpy functions on arrays, each with its definition, and ``ContactMetrics`` computed from a
``RunResult`` that logged the ``"contact"`` signal (columns ``F_true, F_est, F_set, penetration, phase``)
and ``"F_contact"`` (the bed's whole force on the load, world frame).  The phases of the supervisor:
0 approach, 1 descend (position control), 2 force ramp (contact detected, z under force control),
3 hold, 4 lift-off (position control again).  The set point ramps up from the contact detection to
its hold value and, at the end of the hold, may ramp back down before lift-off.

The *contact window* is the samples in phases 2 and 3 (from the supervisor's contact detection until
lift-off starts); a run whose supervisor never detects contact has no window, and the metrics of the
window are None.  ``F_hold`` is the set point of the hold phase (its largest F_set), and the *plateau*
the hold's samples where F_set equals F_hold (before a ramp down); rise, overshoot and settling are
taken against F_hold, settling up to the plateau's end, the steady-state error (F_set - F_true) and
the sensor's bias over the plateau.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from heavyarm.diagrams.run.metrics import high_frequency_share, settling_time, total_variation_rate

PHASES = ("approach", "descend", "force ramp", "hold", "lift-off")
RAMP, HOLD, LIFT = 2, 3, 4
TOUCH_FORCE = 1.0       # N: the load touches the bed when F_true exceeds this (below: rounding of the solver)
# s after the first touch in which the impact peak is taken: the contact mode's half period is 28-70 ms
# (7-18 Hz, docs/contact.md section 1), and in 0.1 s the set point's ramp adds at most a tenth of its value
IMPACT_WINDOW = 0.1
SETTLE_SHARE = 0.05     # settled: within 5 % of the set point
RISE = (0.1, 0.9)       # rise time between 10 % and 90 % of the set point


def first_crossing(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """The first time ``y`` reaches ``level`` (y >= level), linearly interpolated between samples; inf if never."""
    above = np.flatnonzero(y >= level)
    if not above.size:
        return float("inf")
    k = int(above[0])
    if k == 0:
        return float(t[0])
    y0, y1 = y[k - 1], y[k]
    return float(t[k - 1] + (t[k] - t[k - 1]) * (level - y0) / (y1 - y0))


def rise_time(t: np.ndarray, F: np.ndarray, F_ref: float, band=RISE) -> float:
    """Time from the first crossing of ``band[0] * F_ref`` to the first crossing of ``band[1] * F_ref`` [s]
    (interpolated; inf if the force never reaches the upper level).  A first-order response
    F_ref (1 - exp(-t / tau)) gives tau ln 9 for 10-90 %."""
    lo, hi = first_crossing(t, F, band[0] * F_ref), first_crossing(t, F, band[1] * F_ref)
    return hi - lo if np.isfinite(hi) else float("inf")


def overshoot(F: np.ndarray, F_ref: float) -> float:
    """How far the force goes beyond the set point, in per cent of it: 100 max(0, max F - F_ref) / F_ref.
    A second-order step response with damping ratio zeta < 1 gives 100 exp(-zeta pi / sqrt(1 - zeta^2))."""
    return float(100.0 * max(0.0, float(np.max(F)) - F_ref) / F_ref) if F.size and F_ref > 0 else float("nan")


def force_settling_time(t: np.ndarray, F: np.ndarray, F_ref: float, share: float = SETTLE_SHARE) -> float:
    """Time from t[0] until |F - F_ref| stays within ``share * F_ref`` to the end of ``t`` [s] (0 if always
    within, inf if it is outside at the end).  A first-order response gives tau ln(1 / share)."""
    return settling_time(F - F_ref, t, share * F_ref)


def loss_starts(t: np.ndarray, F: np.ndarray, touch: float = TOUCH_FORCE) -> np.ndarray:
    """The times [s] at which each maximal run of samples with ``F`` at or below ``touch`` begins."""
    off = F <= touch
    return t[np.flatnonzero(off & ~np.concatenate(([False], off[:-1])))]


def contact_losses(t: np.ndarray, F: np.ndarray, touch: float = TOUCH_FORCE) -> tuple[int, float]:
    """(count, total time [s]) of the stretches where ``F`` is at or below ``touch`` (the load is off the
    bed).  Each maximal run of off-bed samples is one loss, including one that starts at t[0] or runs to
    the end; its time is the number of its samples times the median sample interval."""
    off = F <= touch
    if not off.any():
        return 0, 0.0
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    return int(loss_starts(t, F, touch).size), float(off.sum() * dt)


def xy_drift(xy: np.ndarray) -> float:
    """max_k |xy_k - xy_0| [m]: how far the tool wanders in the horizontal plane from where it was at
    the first sample (contact detection)."""
    return float(np.max(np.linalg.norm(xy - xy[0], axis=1))) if len(xy) else 0.0


def error_rms_max(err: np.ndarray) -> tuple[float, float]:
    """(RMS, max |err|) of an error signal."""
    return float(np.sqrt(np.mean(err ** 2))), float(np.max(np.abs(err)))


def impact_peak(t: np.ndarray, F: np.ndarray, window: float = IMPACT_WINDOW, touch: float = TOUCH_FORCE) -> tuple[float, float]:
    """(time of the first touch [s], the largest F in [t_touch, t_touch + window] [N]); (inf, 0) if
    ``F`` never exceeds ``touch``."""
    on = np.flatnonzero(F > touch)
    if not on.size:
        return float("inf"), 0.0
    t0 = float(t[on[0]])
    return t0, float(np.max(F[(t >= t0) & (t <= t0 + window)]))


@dataclass
class ContactMetrics:
    """The force metrics of one run of a contact task.  Forces [N], times [s], lengths [m]; None where
    the run has no contact window (the supervisor never detected contact) or no hold phase."""
    touched: bool                  # F_true ever exceeded TOUCH_FORCE
    t_touch: float | None          # first F_true > TOUCH_FORCE
    t_contact: float | None        # the supervisor's contact detection (first sample of phase 2)
    t_lift: float | None           # lift-off starts (first sample of phase 4)
    F_hold: float | None           # the hold set point (the largest F_set in phase 3)
    impact_peak: float             # max F_true within IMPACT_WINDOW of the first touch (0: never touched)
    F_max: float                   # max F_true over the run
    overshoot_pct: float | None    # over F_hold, in the contact window
    rise_time: float | None        # 10-90 % of F_hold, from the contact detection (inf: never reached)
    settling_time: float | None    # within 5 % of F_hold to the plateau's end, from the contact detection (inf: never)
    ss_error_rms: float | None     # F_set - F_true over the plateau (the hold at F_hold)
    ss_error_max: float | None
    estimate_bias: float | None    # mean F_est - F_true over the plateau (the sensor's compensation error)
    losses: int | None             # stretches with F_true <= TOUCH_FORCE in the window from its first touch while
                                   # F_set >= RISE[0] F_hold after the ramp up (1 for the whole window: never touched)
    loss_time: float | None
    first_loss: float | None       # s after the first touch when the first loss begins (None: no loss)
    xy_drift: float | None         # max |xy - xy at contact detection| of the tool inside the window
    penetration_max: float         # the bed's deepest penetration over the run
    tv_per_s: float | None         # summed total variation of the actuator forces per second in the window [N/s, N m/s]
    hf_share: float | None         # mean share over the actuators of power above 5 Hz in the window
    z_error_end: float | None = None   # tool z - plan z at the run's last sample (after lift-off: back on the plan?)

    def to_dict(self) -> dict:
        """Plain data for contact_metrics.json (inf is written as the string "inf")."""
        return {k: ("inf" if isinstance(v, float) and np.isinf(v) else v) for k, v in dataclasses.asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> "ContactMetrics":
        """The inverse of ``to_dict``."""
        return cls(**{k: (float("inf") if v == "inf" else v) for k, v in d.items()})


def contact_metrics(result) -> ContactMetrics:
    """``ContactMetrics`` of a RunResult with the ``"contact"`` signal (and ``tau``; the tool position from
    ``RunResult.tool_position``).

    Args:
        result: a ``RunResult`` of a contact scenario.
    Returns:
        Its ``ContactMetrics`` (definitions in this module's functions).
    """
    t = result.t
    F_true, F_est, F_set = (result.column("contact", c) for c in ("F_true", "F_est", "F_set"))
    pen, phase = result.column("contact", "penetration"), np.rint(result.column("contact", "phase")).astype(int)
    t_touch, peak = impact_peak(t, F_true)
    touched = bool(np.isfinite(t_touch))
    window = (phase == RAMP) | (phase == HOLD)
    hold = phase == HOLD
    F_hold = float(np.max(F_set[hold])) if hold.any() else None
    plateau = hold & (np.abs(F_set - F_hold) <= 1e-6 * abs(F_hold)) if F_hold else hold
    lift = np.flatnonzero(phase == LIFT)
    first = lambda mask: float(t[np.flatnonzero(mask)[0]]) if mask.any() else None   # noqa: E731
    none = dict(overshoot_pct=None, rise_time=None, settling_time=None, losses=None, loss_time=None,
                first_loss=None, xy_drift=None, tv_per_s=None, hf_share=None)
    if window.any():
        # the window from the contact detection to lift-off, contiguous (a later return to phase 2 or 3
        # after lift-off would be a second placement, which the scenario does not do)
        k0 = int(np.flatnonzero(window)[0])
        k1 = int(lift[lift > k0][0]) if (lift > k0).any() else len(t)
        tw, Fw = t[k0:k1], F_true[k0:k1]
        tau = result["tau"][k0:k1]
        dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
        # a loss needs contact first: counted from the first touch, and until the set point, ramping back
        # down, asks for less than RISE[0] of F_hold (below it leaving the bed is what lift-off does)
        on = np.flatnonzero(Fw > TOUCH_FORCE)
        asks = np.flatnonzero(F_set[k0:k1] >= RISE[0] * F_hold) if F_hold else np.arange(len(tw))
        end = int(asks[-1]) + 1 if asks.size else len(tw)
        n, lost = (contact_losses(tw[on[0]:end], Fw[on[0]:end]) if on.size and on[0] < end
                   else (1, float(tw[-1] - tw[0])))
        starts = loss_starts(tw[on[0]:end], Fw[on[0]:end]) if on.size and on[0] < end else tw[:1]
        none["first_loss"] = float(starts[0] - t_touch) if starts.size else None
        none.update(losses=n, loss_time=lost, xy_drift=xy_drift(result.tool_position()[k0:k1, :2]),
                    tv_per_s=float(sum(total_variation_rate(tau[:, i], tw) for i in range(tau.shape[1]))),
                    hf_share=float(np.mean([high_frequency_share(tau[:, i], dt) for i in range(tau.shape[1])])))
        if F_hold and plateau.any():
            k2 = int(np.flatnonzero(plateau)[-1]) + 1        # settled up to the plateau's end
            none.update(overshoot_pct=overshoot(Fw, F_hold), rise_time=rise_time(tw, Fw, F_hold),
                        settling_time=force_settling_time(t[k0:k2], F_true[k0:k2], F_hold))
    ss_rms = ss_max = bias = None
    if plateau.any():
        ss_rms, ss_max = error_rms_max(F_set[plateau] - F_true[plateau])
        bias = float(np.mean(F_est[plateau] - F_true[plateau]))
    return ContactMetrics(touched, t_touch if touched else None, first(phase >= RAMP), first(phase == LIFT), F_hold,
                          peak, float(np.max(F_true)) if len(t) else 0.0, ss_error_rms=ss_rms, ss_error_max=ss_max,
                          estimate_bias=bias, penetration_max=float(np.max(pen)) if len(t) else 0.0,
                          z_error_end=float(-result.tracking_error("z")[-1]) if "x_r" in result and len(t) else None,
                          **none)
