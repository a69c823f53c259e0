"""The comparison report's tables and the paper's claims: the headline table, and each claim of section
4 with the verdict the measured numbers give it."""
from __future__ import annotations



from heavyarm.diagrams.run.metrics import AFTER, AXES, HF_CUTOFF, Metrics, improvement
from heavyarm.diagrams.report.markup import _md_table

CLAIMS = {   # section 4, for the proposed controller (errors in m)
    "x": ("X error 1-2 cm, tracking 30 % better", 0.02, 30.0),
    "y": ("Y error about 5 cm, 30-40 % better", 0.05, 30.0),
    "z": ("Z error within 1 cm", 0.01, None),
}
CHATTER_CLAIM = "IPSMC weakens chattering (smoother than the sign and power laws)"
# Below this RMS error [m] two controllers are not ranked by a percentage: it is 1/100 of the smallest
# error the paper reports (Z within 1 cm), and below it the error is of the order of the 1 ms staircase
# of the sampled plan (the report states the tool's travel per step) and of the plant's rounding, not of
# the reaching law.  100 (b - a) / b of two such numbers is noise in percent.
ERROR_FLOOR = 1e-4
# Bound (40) is "informative" when the measured V comes within this factor of it (tightness = V_max / bound).
INFORMATIVE = 1e-2
TASK_AXES = ("x", "y", "z", "theta_x", "theta_a", "sigma")     # the task coordinates y of eq. 26


def _status(m: Metrics) -> str:
    return "ok" if m.success else m.message


def _headline(metrics: dict) -> list[list[str]]:
    rows = []
    for name, m in metrics.items():
        tr, late = m.tracking, m.tracking_after_4s
        rows.append([name, _status(m)] + [f"{1e3 * tr[a].rms:.3f}" for a in AXES]
                    + [f"{1e3 * late[a].max:.3f}" if late[a] else "-" for a in AXES]
                    + [f"{m.chattering_index:.3f}",
                       f"{sum(c.tv_per_s for c in m.chattering.values()) / 1e3:.4g}",
                       f"{m.force_error.rms_norm:.1f}" if m.force_error else "-",
                       f"{100 * m.saturation_share:.1f}"])
    return rows


def results_table(results: dict) -> str:
    """The comparison table (markdown) of {controller: RunResult}."""
    return _md_table(HEAD, _headline({n: r.metrics for n, r in results.items()}))


HEAD = ["controller", "status", "RMS X [mm]", "RMS Y [mm]", "RMS Z [mm]", "max X after 4 s [mm]",
        "max Y after 4 s [mm]", "max Z after 4 s [mm]", f"HF share > {HF_CUTOFF:g} Hz", "TV [k/s]",
        "force error RMS [N]", "saturated [%]"]


def _tv(m: Metrics) -> float:
    """Summed total variation of the actuator forces per second [N/s, N m/s]."""
    return sum(c.tv_per_s for c in m.chattering.values())


def _versus(ours: float, theirs: float, other: str, better: float, floor: float) -> tuple[str, str]:
    """One comparison of RMS errors [m]: (text, "met" | "not met" | "unresolved").  No percentage
    when the other's error is below ``floor``: against a near-zero baseline a percentage says nothing."""
    f = f"{1e3 * floor:g} mm"
    if ours < floor and theirs < floor:
        return f"both below {f} vs {other}", "unresolved"
    if theirs < floor:
        return f"{other} below {f}, ipsmc {1e3 * ours:.3g} mm", "not met"
    imp = improvement(ours, theirs)
    return f"{imp:+.1f} % vs {other}", "met" if imp >= better else "not met"


def _chattering_claim(metrics: dict) -> tuple[list[str], str]:
    """The row and the sentence of the chattering claim: IPSMC against power and sign, on the actuators'
    total variation (TV) and high-frequency share (HF)."""
    ours = metrics["ipsmc"]
    ran = [o for o in ("power", "sign") if o in metrics]
    others = [o for o in ran if metrics[o].success]
    lost = [o for o in ran if not metrics[o].success]     # a diverged law is no smoother
    if not ours.success:
        return ([CHATTER_CLAIM, "-", "-", "not reproduced (the run diverged)"],
                f"- Chattering: the paper claims {CHATTER_CLAIM}; the ipsmc run diverged ({ours.message}).")
    if ours.duration < AFTER:
        return ([CHATTER_CLAIM, "-", "-", f"not evaluated (the run is shorter than {AFTER:g} s)"],
                f"- Chattering: the paper claims {CHATTER_CLAIM}; the run is shorter than {AFTER:g} s, so this "
                "claim is not evaluated.")
    if not ran:
        return ([CHATTER_CLAIM, "-", "-", "not evaluated (needs the power and sign runs)"],
                f"- Chattering: the paper claims {CHATTER_CLAIM}; neither power nor sign ran, so it is not evaluated.")
    if not others:
        return ([CHATTER_CLAIM, f"TV {_tv(ours) / 1e3:.4g} kN/s", " and ".join(lost) + " diverged",
                 "agrees (the other laws diverged)"],
                f"- Chattering: the paper claims {CHATTER_CLAIM}; {' and '.join(lost)} diverged, ipsmc did not. "
                "Verdict: agrees (the other laws diverged).")
    names = ["ipsmc"] + others
    tv = {n: _tv(metrics[n]) for n in names}
    hf = {n: metrics[n].chattering_index for n in names}
    lower_tv = [o for o in others if tv["ipsmc"] < tv[o]]
    lower_hf = [o for o in others if hf["ipsmc"] < hf[o]]
    if len(lower_tv) == len(others) and len(lower_hf) == len(others):
        verdict = "agrees" + (f" ({', '.join(lost)} diverged)" if lost else "")
    elif not lower_tv and not lower_hf:
        verdict = "does not agree"
    else:
        verdict = ("partly: lower TV than " + (", ".join(lower_tv) or "none") + "; lower HF share than "
                   + (", ".join(lower_hf) or "none"))
    measured = (f"TV {' / '.join(f'{tv[n] / 1e3:.4g}' for n in names)} kN/s, HF {' / '.join(f'{hf[n]:.3f}' for n in names)}"
                f" ({' / '.join(names)})")
    ratio = (", ".join(f"{o} {tv[o] / tv['ipsmc']:.2g}x" for o in others) + " the TV of ipsmc") if tv["ipsmc"] > 0 else ""
    return ([CHATTER_CLAIM, measured, ratio or "-", verdict],
            f"- Chattering: the paper claims {CHATTER_CLAIM}; the actuators' total variation per second is {measured}"
            + (f" ({ratio})" if ratio else "") + f". Verdict: {verdict}.")


def _vibration_md(metrics: dict) -> list[str]:
    """The residual-vibration table (issue 12): after the plan ends, per axis, the true tool point's
    peak-to-peak, dominant frequency and settling time to 1 cm; during the motion, the share of the
    tracking error above the boom's first bending frequency."""
    from heavyarm.diagrams.run.metrics import FIRST_BENDING_HZ, SETTLE_BAND
    rows = []
    for name, m in metrics.items():
        if not m.vibration:
            continue
        v = m.vibration
        rows.append([name] + [f"{1e3 * v[a].peak_to_peak:.3g}" for a in AXES]
                    + [f"{v[a].dominant_hz:.2g}" for a in AXES]
                    + [("never" if v[a].settling_time == float("inf") else f"{v[a].settling_time:.2f}") for a in AXES]
                    + [f"{max(v[a].hf_error_share for a in AXES):.3f}"])
    if not rows:
        return ["## Residual vibration", "", "The runs end before the plan does: no residual vibration to measure.", ""]
    head = (["controller"] + [f"p-p {a.upper()} [mm]" for a in AXES] + [f"f {a.upper()} [Hz]" for a in AXES]
            + [f"settle {a.upper()} [s]" for a in AXES] + [f"error share > {FIRST_BENDING_HZ:g} Hz (max axis)"])
    return ["## Residual vibration", "",
            f"After the plan ends: peak-to-peak of the true tool point per axis, its dominant frequency, and the time "
            f"until it stays within {1e3 * SETTLE_BAND:g} mm of the reference; during the motion, the share of the "
            f"tracking error's power above the boom's first bending frequency ({FIRST_BENDING_HZ:g} Hz at full extension, "
            "docs/flexible_boom.md).", "", _md_table(head, rows), ""]


def claims_table(metrics: dict, floor: float = ERROR_FLOOR) -> tuple[list[list[str]], list[str]]:
    """The paper's claims against {controller: Metrics}: table rows [claim, measured, comparison, verdict]
    and one sentence per claim.  Every verdict follows from the numbers: an error claim agrees when the
    maximum error after 4 s is within the claim's bound and the RMS after 4 s is at least the claimed
    per cent better than sign and power; comparisons where both errors are below ``floor`` [m] are
    "not resolved" (no percentage); runs shorter than 4 s are "not evaluated"."""
    rows, words = [], []
    ours = metrics.get("ipsmc")
    if ours is None:
        return rows, ["The proposed controller (ipsmc) was not run, so the paper's claims are not checked."]
    f = f"{1e3 * floor:g} mm"
    for ax, (claim, bound, better) in CLAIMS.items():
        late = ours.tracking_after_4s[ax]
        if not ours.success:
            rows.append([claim, "-", "-", "not reproduced (the run diverged)"])
            words.append(f"- {ax.upper()}: the paper claims {claim.lower()}; the ipsmc run diverged ({ours.message}).")
            continue
        if not late:
            verdict = f"not evaluated (the run ends before the claim's window after {AFTER:g} s)"
            rows.append([claim, "-", "-", verdict])
            words.append(f"- {ax.upper()}: the paper claims {claim.lower()}; the run ends before {AFTER:g} s, "
                         f"so this claim is not evaluated.")
            continue
        err = late.max
        ok_err = err <= bound
        cmp = []
        if better is not None:
            for other in ("sign", "power"):
                m = metrics.get(other)
                if m is None:
                    continue
                if not m.success:       # also one that diverged before the claim's window
                    cmp.append((f"{other} diverged", "met"))
                    continue
                if not m.tracking_after_4s[ax]:
                    continue
                cmp.append(_versus(late.rms, m.tracking_after_4s[ax].rms, other, better, floor))
        status = {s for _, s in cmp}
        if not ok_err or "not met" in status:
            verdict = "does not agree"
        elif better is not None and not cmp:
            verdict = "within the bound; the improvement is not evaluated (no sign or power run)"
        elif status == {"unresolved"}:
            verdict = f"within the bound; the improvement is not resolved (both below {f})"
        elif "unresolved" in status:
            verdict = f"agrees where resolved (some errors below {f})"
        else:
            verdict = "agrees"
        cmp_text = ", ".join(c for c, _ in cmp) or "-"
        rows.append([claim, f"{1e3 * err:.3g} mm max, {1e3 * late.rms:.3g} mm RMS after 4 s", cmp_text, verdict])
        words.append(f"- {ax.upper()}: the paper claims {claim.lower()}; the simulation gives a maximum error of "
                     f"{1e3 * err:.3g} mm after 4 s (bound {1e3 * bound:.0f} mm: {'within' if ok_err else 'outside'})"
                     + (f", and on the RMS after 4 s: {cmp_text} (claimed >= {better:g} % better)"
                        if better is not None else "") + f". Verdict: {verdict}.")
    row, sentence = _chattering_claim(metrics)
    rows.append(row)
    words.append(sentence)
    return rows, words
