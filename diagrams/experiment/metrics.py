"""Metrics of a run (DESIGN.md): tracking errors per axis, chattering per actuator, force error,
and improvement percentages between controllers."""
from __future__ import annotations

import functools

import numpy as np

AXES = ("x", "y", "z")
AFTER = 4.0                 # s: the regime the paper discusses ("after 4 s")
HF_CUTOFF = 5.0             # Hz: chattering power is the share above this frequency
JOINTS = ("q1", "q2", "q3", "q4", "q5", "q6")


def error_stats(err: np.ndarray) -> dict:
    return {"rms": float(np.sqrt(np.mean(err ** 2))), "max": float(np.max(np.abs(err))),
            "final": float(abs(err[-1]))}


def total_variation_rate(u: np.ndarray, t: np.ndarray) -> float:
    """sum |u_{k+1} - u_k| / duration: how much an actuator signal moves per second."""
    span = t[-1] - t[0]
    return float(np.abs(np.diff(u)).sum() / span) if span > 0 else 0.0


def high_frequency_share(u: np.ndarray, dt: float, cutoff: float = HF_CUTOFF) -> float:
    """Share of the (linearly detrended) signal's power above ``cutoff`` Hz."""
    n = len(u)
    if n < 4:
        return 0.0
    k = np.arange(n)
    u = u - np.polyval(np.polyfit(k, u, 1), k)
    P = np.abs(np.fft.rfft(u)) ** 2
    f = np.fft.rfftfreq(n, dt)
    total = P[1:].sum()
    return float(P[f > cutoff].sum() / total) if total > 0 else 0.0


def compute_metrics(result) -> dict:
    """Metrics from a RunResult's series (only from what is saved, so they can be recomputed)."""
    t = result.t
    s = result.series
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    late = t >= AFTER
    m = {"status": result.status, "duration": float(t[-1]) if len(t) else 0.0, "tracking": {}, "tracking_after_4s": {}}
    for i, ax in enumerate(AXES):
        err = s["x_r"][:, i] - s["x_e"][:, i]
        m["tracking"][ax] = error_stats(err)
        m["tracking_after_4s"][ax] = error_stats(err[late]) if late.any() else None
    tau = s["tau"]
    m["chattering"] = {
        j: {"tv_per_s": total_variation_rate(tau[:, i], t),
            "hf_share": high_frequency_share(tau[:, i], dt)} for i, j in enumerate(JOINTS)}
    m["chattering_hf_cutoff_hz"] = HF_CUTOFF
    # One comparable number per run: the mean high-frequency share over the actuators after the
    # start-up transient (t >= 1 s).
    m["chattering_index"] = float(np.mean([high_frequency_share(tau[t >= 1.0, i], dt) for i in range(6)])) \
        if (t >= 1.0).sum() > 4 else 0.0
    ferr = s["F_d"] - s["F_e"]
    m["force_error"] = {"rms_norm": float(np.sqrt(np.mean(np.sum(ferr ** 2, axis=1)))),
                        "max_norm": float(np.max(np.linalg.norm(ferr, axis=1)))}
    if "saturated" in s:
        m["saturation_share"] = float(s["saturated"].any(axis=1).mean())
    else:   # controllers whose saturation is Drake's Saturation system: compare with the limits
        limits = _effort_limits()
        m["saturation_share"] = float((np.abs(tau) >= limits * (1 - 1e-12)).any(axis=1).mean())
    return m


@functools.lru_cache(maxsize=1)
def _effort_limits() -> np.ndarray:
    from heavyarm.diagrams.recipe.plant import make_model_plant
    from heavyarm.diagrams.recipe.arm import effort_limits
    return effort_limits(make_model_plant())


def improvement(metric_ours: float, metric_theirs: float) -> float:
    """Improvement of ours over theirs in percent: 100 (theirs - ours) / theirs (positive = ours smaller)."""
    return float(100.0 * (metric_theirs - metric_ours) / metric_theirs) if metric_theirs > 0 else float("nan")
