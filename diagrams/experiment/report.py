"""``heavyarm compare``: every controller on one scenario, and the report a reader can trust."""
from __future__ import annotations

import base64
import dataclasses
import csv
import io
import json
import os
import sys
from pathlib import Path

import numpy as np

from heavyarm.diagrams.experiment import place_report
from heavyarm.diagrams.experiment.metrics import AFTER, AXES, HF_CUTOFF, Metrics, compute_metrics, improvement
from heavyarm.diagrams.experiment.output import Staging
from heavyarm.diagrams.experiment.playback import BEND_SCALE, COLOR_NAMES, FPS, color_of, write_static_html
from heavyarm.diagrams.experiment.result import RunResult
from heavyarm.diagrams.experiment.scenario import Scenario, dump_scenario
from heavyarm.diagrams.experiment.simulation import simulate
from heavyarm.diagrams.recipe.figure5 import SLIDING_MODE
from heavyarm.systems.kinematics import JOINT_NAMES

ROOT = Path(__file__).resolve().parents[2]    # the repository (docs/, reports/) when run from a checkout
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


def save_series(result: RunResult, path: Path) -> None:
    """Every logged signal of ``result``, its sample times and actuator limits, as a compressed npz
    (plain arrays only: it loads without pickle)."""
    extra = {k: json.dumps(getattr(result, k)) for k in ("lyapunov", "plan_check", "plan_end")
             if getattr(result, k) is not None}
    if getattr(result, "events", None):     # the place supervisor's switches (issue 13)
        extra["events"] = json.dumps([list(e) for e in result.events])
    labels = json.dumps({"columns": result.columns, "units": result.units})
    if result.velocity_limits is not None:
        extra["velocity_limits"] = result.velocity_limits
    np.savez_compressed(path, t=result.t, limits=result.limits, labels=labels, **extra, **result.signals)


def load_series(path: Path) -> RunResult:
    """A RunResult (signals, limits; no metrics) from a file of ``save_series``."""
    data = np.load(path, allow_pickle=False)
    meta = ("t", "limits", "labels", "lyapunov", "plan_check", "plan_end", "velocity_limits", "events")
    extra = {k: json.loads(str(data[k])) for k in meta[3:6] if k in data.files}
    if "events" in data.files:
        extra["events"] = [tuple(e) for e in json.loads(str(data["events"]))]
    if "velocity_limits" in data.files:
        extra["velocity_limits"] = data["velocity_limits"]
    labels = json.loads(str(data["labels"]))
    signals = {k: data[k] for k in data.files if k not in meta}
    columns = {n: tuple(c) for n, c in labels["columns"].items()}
    units = {n: tuple(u) for n, u in labels["units"].items()}
    return RunResult("", Path(path).stem.replace("series_", ""), data["t"], signals, columns, units, data["limits"],
                     **extra)


def _deg(unit: str) -> tuple[float, str]:
    """(factor, unit) to show a joint quantity: radians in degrees, the rest as logged."""
    return (180 / np.pi, unit.replace("rad", "deg")) if unit.startswith("rad") else (1.0, unit)


def _figures(results: dict, scenario: Scenario, fig_dir: Path, skip=(), workers: int | None = None) -> list[tuple[str, str]]:
    """Every figure of the report (PNG into ``fig_dir``) but those named in ``skip``; returns [(file name,
    caption)].  Each controller has its colour of ``COLORS`` in every figure.

    The figures are laid out and rendered by ``workers`` processes (default: up to 2 cores; forked,
    so they share the results without copying), each rendering every ``workers``-th figure; the
    files are the same as from one process."""
    fig_dir.mkdir(parents=True, exist_ok=True)
    workers = workers or min(2, os.cpu_count() or 1)
    if workers < 2 or not hasattr(os, "fork"):
        return _draw_figures(results, scenario, fig_dir, 0, 1, skip)
    children = []
    try:
        for k in range(1, workers):
            pid = os.fork()
            if pid == 0:                # the worker: its share of the figures, then leave at once
                code = 1
                try:
                    _draw_figures(results, scenario, fig_dir, k, workers, skip)
                    code = 0
                except BaseException:   # noqa: BLE001 (reported by the parent as a failed worker)
                    import traceback
                    traceback.print_exc()
                finally:
                    os._exit(code)
            children.append(pid)
        out = _draw_figures(results, scenario, fig_dir, 0, workers, skip)
    finally:
        failed = [pid for pid in children if os.waitpid(pid, 0)[1] != 0]
    if failed:
        raise RuntimeError(f"drawing the report's figures failed in {len(failed)} worker process(es)")
    return out


def _draw_figures(results: dict, scenario: Scenario, fig_dir: Path, share: int, shares: int, skip=()):
    """``_figures`` in one process: the figures with index = ``share`` (mod ``shares``) are built, laid
    out and saved, the others only listed (share 0, the caller's process, returns the whole list and
    renders the diagram's picture)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = []
    first = next(iter(results.values()))
    t = first.t
    sliding = {n: r for n, r in results.items() if n in SLIDING_MODE and "s" in r}

    def figure(name, caption):
        """Runs the decorated ``draw() -> Figure`` and saves its figure as ``name`` when the figure is
        this process's share (and not in ``skip``); lists (name, caption) in every process."""
        def run(draw):
            if name in skip:
                return
            if len(out) % shares == share:
                fig = draw()
                fig.tight_layout()
                fig.savefig(fig_dir / name, dpi=90)
                plt.close(fig)
            out.append((name, caption))
        return run

    def legend(ax, **kw):
        ax.legend(fontsize=7, **kw)

    def label_panels(axs, titles, ylabels):
        """Each panel's title and y label (in reading order), and "t [s]" under the bottom row."""
        for ax, title, ylabel in zip(axs.flat, titles, ylabels):
            ax.set_title(title, fontsize=9)
            ax.set_ylabel(ylabel, fontsize=8)
        for ax in axs[-1]:
            ax.set_xlabel("t [s]", fontsize=8)

    order = {n: len(results) - i for i, n in enumerate(results)}

    def style(name, lw=0.9):
        """Colour, width and draw order of ``name``: the first controller (ipsmc) is drawn on top."""
        return {"color": color_of(name), "lw": lw, "zorder": 2 + order.get(name, 0), "label": name}

    units = first.units["state"]

    def joint_grid(value, scale, ylabel, plan, name, caption):
        """One panel per joint (named), ``value(r)[:, i] * scale(unit)`` of every controller."""
        @figure(name,
                caption)
        def draw():
            fig, axs = plt.subplots(2, 3, figsize=(12, 5.5), sharex=True)
            for i, ax in enumerate(axs.flat):
                k, u = scale(units[i])
                if plan:
                    ax.plot(t, first["state_r"][:, i] * k, "k--", lw=1.5, label="plan q_r")
                for n, r in results.items():
                    ax.plot(r.t, value(r)[:, i] * k, **style(n))
                ax.ticklabel_format(axis="y", useOffset=False)
                ax.set_title(JOINT_NAMES[i], fontsize=9)
                ax.set_ylabel(ylabel.format(joint=JOINT_NAMES[i].split("_")[0], unit=u), fontsize=8)
            for ax in axs[-1]:
                ax.set_xlabel("t [s]", fontsize=8)
            legend(axs[0, 0])
            return fig

    joint_grid(lambda r: r["state"][:, :6], _deg, "{joint} [{unit}]", True, "fig07_joint_plan.png",
               "Figure 7: the joint plan q_r (black dashed) and every controller's actual joints q (logged state), "
               "per joint.")
    joint_grid(lambda r: r["state_r"][:, :6] - r["state"][:, :6],
               lambda u: (1e3, "mm") if u == "m" else _deg(u), "q_r - q [{unit}]", False, "fig07b_joint_error.png",
               "Joint tracking error q_r - q of every controller, per joint (prismatic joints in mm, revolute in deg).")

    @figure("fig08_cartesian_path.png",
            "Figure 8: the tool point's path in the base frame, to scale (equal "
            "aspect: a millimetre error is invisible here; figures 9-11 and the per-controller panels show it).")
    def draw():
        fig, (top, side) = plt.subplots(1, 2, figsize=(11, 5))
        for ax, (i, j), title in ((top, (0, 1), "top view (X-Y)"), (side, (1, 2), "side view (Y-Z)")):
            ax.plot(first["x_r"][:, i], first["x_r"][:, j], "k--", lw=1.5, label="reference x_r")
            ax.plot(*first["x_r"][0, [i, j]], "ko", ms=4, label="start")
            ax.plot(0.0, 0.0, "k+", ms=10, label="base origin")
            for name, r in results.items():
                ax.plot(r["x_e"][:, i], r["x_e"][:, j], **style(name, 1.0))
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel(f"{'XYZ'[i]} [m]"); ax.set_ylabel(f"{'XYZ'[j]} [m]"); ax.set_title(title, fontsize=9)
            ax.grid(alpha=0.3)
        legend(top)
        return fig

    for i, ax_name in enumerate(AXES):
        @figure(f"fig{9 + i:02d}_{ax_name}_tracking.png",
                f"Figure {9 + i}: {ax_name.upper()} of the tool point, every controller against the reference, and "
                f"the error |x_r - x_e| beneath on a log scale (dotted: the {1e3 * ERROR_FLOOR:g} mm floor below which "
                "the claims table ranks no controller).")
        def draw():
            fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, gridspec_kw={"height_ratios": [1, 1.4]})
            a1.plot(t, first["x_r"][:, i], "k--", lw=1.5, label="reference x_r")
            for name, r in results.items():
                a1.plot(r.t, r["x_e"][:, i], **style(name, 1.0))
                err = np.maximum(1e3 * np.abs(r.tracking_error(ax_name)), 1e-7)
                a2.semilogy(r.t, err, **style(name, 0.8))
            a2.axhline(1e3 * ERROR_FLOOR, color="0.4", ls=":", lw=1, label=f"floor {1e3 * ERROR_FLOOR:g} mm")
            a1.set_ylabel(f"{ax_name.upper()} [m]"); a2.set_ylabel(f"|x_r - x_e|, {ax_name.upper()} [mm]")
            a2.set_xlabel("t [s]")
            a2.set_ylim(bottom=max(a2.get_ylim()[0], 1e-6))
            legend(a1, ncol=3); legend(a2, ncol=3)
            return fig

    @figure("fig15_error_per_controller.png",
            "Tracking error x_r - x_e of the tool point, one row per controller "
            "and one column per axis, each panel on its own scale (so that controllers whose errors differ by "
            "a few per cent, such as ipsmc and power, can be read).")
    def draw():
        fig, axs = plt.subplots(len(results), 3, figsize=(12, 1.9 * len(results) + 0.6), sharex=True, squeeze=False)
        for row, (name, r) in zip(axs, results.items()):
            for ax, ax_name in zip(row, AXES):
                e = 1e3 * r.tracking_error(ax_name)
                ax.plot(r.t, e, color=color_of(name), lw=0.8)
                ax.set_title(f"{name}: {ax_name.upper()}, RMS {np.sqrt(np.mean(e ** 2)):.3g} mm", fontsize=8)
                ax.set_ylabel(f"x_r - x_e [mm]", fontsize=7)
                ax.tick_params(labelsize=7)
        for ax in axs[-1]:
            ax.set_xlabel("t [s]", fontsize=8)
        return fig

    tau_units = tuple("N" if u == "m" else "N m" for u in units[:6])   # the joints' own units: m -> N, rad -> N m
    @figure("fig12_control_forces.png",
            "Applied actuator forces tau (after the saturation) of every controller, "
            "per joint.")
    def draw():
        fig, axs = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
        for name, r in results.items():
            for j, ax in enumerate(axs.flat):
                ax.plot(r.t, r["tau"][:, j] / 1e3, **style(name, 0.7))
        label_panels(axs, JOINT_NAMES, [f"tau [k{u}]" for u in tau_units])
        legend(axs[0, 0])
        return fig

    @figure("fig13_sliding_variable.png",
            "The sliding variable s (eq. 17, SI) of the sliding-mode position loops, "
            "per task axis, log scale.")
    def draw():
        fig, axs = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
        task = first.columns.get("s", ("x", "y", "z", "theta_x", "theta_a", "sigma"))
        s_units = first.units.get("s", ("m/s",) * 3 + ("rad/s",) * 2 + ("m/s",))
        for name, r in sliding.items():
            for j, ax in enumerate(axs.flat):
                ax.semilogy(r.t, np.maximum(np.abs(r["s"][:, j]), 1e-12), **style(name, 0.7))
        label_panels(axs, [f"s_{a}" for a in task], [f"|s_{a}| [{u}]" for a, u in zip(task, s_units)])
        if sliding:
            legend(axs[0, 0])
        return fig

    @figure("fig14_force_error.png",
            "Force error F_d - F_e at the payload weld (the sensor's filtered reading), "
            "per axis of the base frame.")
    def draw():
        fig, axs = plt.subplots(3, 1, figsize=(9, 6), sharex=True)
        for name, r in results.items():
            if "F_e" in r:
                for j, ax in enumerate(axs):
                    ax.plot(r.t, r["F_d"][:, j] - r["F_e"][:, j], **style(name, 0.7))
        for j, ax in enumerate(axs):
            ax.set_ylabel(f"F_d,{'xyz'[j]} - F_e,{'xyz'[j]} [N]", fontsize=8)
        axs[-1].set_xlabel("t [s]")
        legend(axs[0], ncol=3)
        return fig

    ly = {n: r for n, r in sliding.items() if r.lyapunov and "V" in r}
    if ly:
        @figure("fig16_lyapunov.png",
                "Lyapunov function V(t) of each sliding-mode run (log scale) against the "
                "ultimate bound (40) as printed (dashed) and with n sigma phi for n axes (dotted); the check starts "
                "after the transient (grey line, 1 s).")
        def draw():
            fig, axs = plt.subplots(1, len(ly), figsize=(4 * len(ly) + 1, 3.8), sharey=True, squeeze=False)
            late = [r["V"][r.t >= 1.0, 0] for r in ly.values()]
            floor = min((v[v > 0].min() for v in late if (v > 0).any()), default=1e-12) / 100
            for ax, (name, r) in zip(axs[0], ly.items()):
                ax.semilogy(r.t, np.maximum(r["V"][:, 0], floor), color=color_of(name), lw=0.9, label=f"V, {name}")
                ax.axhline(r.lyapunov["bound"], color="k", ls="--", lw=1.2, label="bound (40)")
                ax.axhline(r.lyapunov["bound_n_axes"], color="k", ls=":", lw=1.2, label="bound (40), n axes")
                ax.axvline(1.0, color="0.6", lw=0.8)
                ax.set_title(f"{name}: V_max / bound = {r.lyapunov['tightness']:.2g}", fontsize=9)
                ax.set_xlabel("t [s]")
                legend(ax)
            axs[0, 0].set_ylabel(f"V = 1/2 s^T D_x s [{next(iter(ly.values())).units['V'][0]}]")
            axs[0, 0].set_ylim(bottom=floor)
            return fig

    ended = {n: r for n, r in results.items() if r.plan_end is not None and (r.t >= r.plan_end).any()}
    if ended:
        @figure("fig17_residual_vibration.png",
                "Residual vibration: the true tool point (on a flexible boom the "
                "bent one) minus the held reference after the plan ends, every controller, per axis.")
        def draw():
            fig, axs = plt.subplots(1, 3, figsize=(12, 3.6), sharex=True)
            for name, r in ended.items():
                after = r.t >= r.plan_end
                res = r.tool_position()[after] - r["x_r"][after, :3]
                for i, ax in enumerate(axs):
                    ax.plot(r.t[after] - r.plan_end, 1e3 * res[:, i], color=color_of(name), lw=0.9, label=name)
            for i, ax in enumerate(axs):
                ax.set_title(f"{AXES[i].upper()}", fontsize=9)
                ax.set_xlabel("t after the plan ends [s]")
            axs[0].set_ylabel("tool - reference [mm]")
            axs[0].legend(fontsize=7)
            return fig

    if "ipsmc" in results and share == 0:
        from heavyarm.diagrams.experiment.diagram import diagram_graphviz, render
        png = render(diagram_graphviz(scenario, "ipsmc"), "png")
        if png is not None:
            (fig_dir / "diagram_ipsmc.png").write_bytes(png)
            out.append(("diagram_ipsmc.png", "The ipsmc diagram as built (Drake's GetGraphvizString, one level "
                        "deep): the blocks of the paper's figure 5 with their named ports."))
    return out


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


def _md_table(head, rows):
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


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
    from heavyarm.diagrams.experiment.metrics import FIRST_BENDING_HZ, SETTLE_BAND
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


def provenance() -> dict:
    """What made this report: git commit (with a flag for local changes outside reports/), Drake
    version, date (UTC) and machine."""
    import datetime
    import importlib.metadata
    import platform
    import subprocess

    def git(*args):
        try:
            p = subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, timeout=10)
        except (OSError, subprocess.SubprocessError):
            return None
        return p.stdout.strip() if p.returncode == 0 else None

    commit = git("rev-parse", "--short", "HEAD") if (ROOT / "pyproject.toml").is_file() else None
    if commit is None:
        commit = "not a git checkout"
    elif git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)reports"):
        commit += " + local changes"
    try:
        drake = importlib.metadata.version("drake")
    except importlib.metadata.PackageNotFoundError:
        import pydrake
        drake = getattr(pydrake, "__version__", "unknown")
    from heavyarm.diagrams.experiment.bench import machine
    m = machine()
    return {"commit": commit, "drake": drake,
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": f"{m['cpu']}, {m['cores']} cores, {platform.system()} {platform.machine()}",
            "python": m["python"]}


def _provenance_line(p: dict) -> str:
    return (f"Provenance: commit `{p['commit']}`, Drake {p['drake']}, written {p['date']} on {p['machine']}, "
            f"Python {p['python']}.")


def _colors_line(names) -> str:
    return ("Colours (the same in every figure and in the playback, where each arm's orange parts are painted "
            "in its controller's colour): " + ", ".join(
                f"{n} {COLOR_NAMES.get(color_of(n), 'grey')} (`{color_of(n)}`)" for n in names)
            + "; black dashed: the plan.")


def _doc(out: Path, name: str) -> str:
    """A link to docs/<name> relative to the report folder ``out`` when both are in this checkout."""
    target = ROOT / "docs" / name
    try:
        if target.exists() and Path(out).resolve().is_relative_to(ROOT):
            return f"[docs/{name}]({os.path.relpath(target, Path(out).resolve())})"
    except (OSError, ValueError):
        pass
    return f"`docs/{name}`"


def _controllers_md(s: Scenario, names, out: Path) -> list[str]:
    """What each controller is: its equations, which are the paper's and which baselines, and the reading taken."""
    readings, errata = _doc(out, "readings.md"), _doc(out, "errata.md")
    sm, fl = s.sliding_mode, s.force
    unit = ("the law reads s in mm/s and gives N (N mm on the rotations): the paper's N-mm-s, converted at one "
            "boundary" if sm.units == "mm" else "the law reads s in m/s and gives N (SI)")
    scale = "W = I (force-level, as eq. 24 prints it)" if sm.reaching_scale == "force" else \
        "W = D_y (the reaching term as an acceleration)"
    if fl.mixing in ("task", "task_additive"):
        pos = ", ".join(a for a, k in zip(TASK_AXES, fl.task_selection) if k)
        force = ", ".join(a for a, k in zip(TASK_AXES, fl.task_selection) if not k)
        mixing = (f"eq. 26 read in task space (ERRATA R3, P1, P5; {readings} section 1), `mixing: {fl.mixing}`: "
                  "`tau = J_y^T [D_y delta_ddot_S + C_y delta_dot_S + G_y + S W rho(s) + (I - S) [F_f - F_d; 0]]`, "
                  f"position control along {pos}, force control along {force or 'none'} "
                  + ("throughout, also in free space (`force.engage: always`, the earlier reading)"
                     if fl.engage == "always" else "in contact only: free motion is position-controlled on every "
                     f"axis (`force.engage: contact`; {readings} section 1.5)"))
    else:
        mixing = (f"eq. 26 on joints, `mixing: {fl.mixing}` (ERRATA P4): `tau = S tau_p + (I - S) tau_f` with the "
                  f"joint selection {fl.selection}")
    payload = s.controller_model.payload_weight
    model_note = (" (the hybrid loops' position model without the payload: the joint additive reading, ERRATA P4)"
                  if fl.mixing == "additive" else "")
    lines = ["## The controllers", "",
             f"Every controller runs on the same plant, plan, disturbance and seed; every model is the controllers' "
             f"model (`controller_model`: the arm with a {payload:g} N payload){model_note}, and every controller "
             "gets the same compensation of the believed joint friction. The readings taken are argued in "
             f"{readings}; ERRATA ids name sections of {errata}.", "",
             "- **ipsmc** (the paper's proposal): the hybrid loop of figure 5. Impedance filter, eqs. 12-13, on the "
             "plan (ERRATA R5): `x_d = x_r + H(s) (F_d - F_e)`, `H(s) = 1 / (M_d s^2 + B_d s + K_d)`; tracking error and "
             "sliding surface, eqs. 14, 15, 17: `e = x_d - x_e`, `delta_dot = xdot_d + Lambda e`, `s = e_dot + Lambda e`; "
             "position law, eq. 24: `F_p = D_x delta_ddot + C_x delta_dot + G_x + W rho(s)` with the reaching law of "
             "eq. 19, `rho(s) = eps nfal(s, alpha1, alpha2, mu) + k1 |s|^beta1 sign(s) + k2 |s|^beta2 sign(s)`, nfal of "
             f"eq. 18 (the k2 term with sign(s): ERRATA S1; nfal at |s| = mu: S2); {unit} (ERRATA R1), {scale} (P6); "
             f"force law, eq. 25: `F_f = F_d + K_fp (F_d - F_e)`; selection: {mixing}.",
             f"- **power** (the paper's comparison law): the same loop with `rho(s) = eps |s|^alpha sign(s)`, "
             f"alpha = {sm.laws.power_alpha:g}; the paper names the common power law but does not print it.",
             "- **sign** (the paper's comparison law): the same loop with the step law `rho(s) = eps sign(s)` that "
             "section 3.2 starts from.",
             f"- **computed_torque** (a baseline, not in the paper): Drake's InverseDynamicsController on the joint plan, "
             f"`tau = M(q) (qddot_r + 2 omega_n (qdot_r - qdot) + omega_n^2 (q_r - q)) + C(q, qdot) qdot + G(q)`, "
             f"omega_n = {s.baselines.omega_n:g} rad/s; no impedance filter, no force loop.",
             "- **impedance** (a baseline, not in the paper): the impedance filter of eqs. 12-13 and a task-space "
             "computed torque on its output, `F = D_y (yddot_d + 2 omega_n e_dot + omega_n^2 e) + C_y delta_dot + G_y`, "
             f"`tau = J_y^T F` (the sliding-mode loop with a linear law and W = D_y), omega_n = {s.baselines.omega_n:g} "
             "rad/s; no force loop.", ""]
    return lines



def _parameters_md(s: Scenario) -> list[str]:
    """The key parameters, read from the scenario (no pipes inside cells: the tables are markdown)."""
    imp, sm, p, fl, d, tr = s.impedance, s.sliding_mode, s.sliding_mode.laws, s.force, s.disturbance, s.trajectory
    if fl.mixing in ("task", "task_additive"):
        sel = (f"{fl.mixing}; task S = {[int(x) for x in fl.task_selection]} on [x, y, z, theta_x, theta_a, sigma] "
               f"(1 = position), force axes engaged {'always' if fl.engage == 'always' else 'in contact only'}")
    else:
        sel = f"{fl.mixing}; joint S = {[int(x) for x in fl.selection]} on q1..q6 (1 = position)"
    filt = (f"first order, tau = {1e3 * fl.sensor_filter:.3g} ms ({1 / (2 * np.pi * fl.sensor_filter):.3g} Hz)"
            if fl.sensor_filter > 0 else "none")
    sgn = {"sign": "sign(qdot) (literal)", "tanh": f"tanh(qdot / {d.sign_velocity:g})",
           "threshold": f"sign(qdot) where abs(qdot) > {d.sign_velocity:g}"}.get(d.sign_form, d.sign_form)
    per = ("[sin, cos, sin](w t) on joints 1-3" if d.periodic_where == "joints123"
           else "[sin, cos, sin](w t) as a tool force")
    dist = (f"{d.scale:g} x ({d.sign_gain:g} {sgn} + {d.viscous_gain:g} qdot + {d.periodic_amplitude:g} {per}, "
            f"w = {d.periodic_frequency:.4g} rad/s" + (f", + white noise std {d.noise_std:g}" if d.noise_std else "")
            + ")") if d.enabled else "off"
    plan = (f"quintic q_init -> q_end over {tr.plan_duration:g} s, then hold" if tr.kind == "quintic"
            else "the paper's cubic (ERRATA E2)")

    def body(b):
        k = b.link_mass_scale * np.asarray(b.link_mass_scales, float)
        scales = f"{k[0]:g}" if np.all(k == k[0]) else ", ".join(f"{x:g}" for x in k)
        return (f"payload {b.payload_weight:g} N ({b.payload_mass:.4g} kg); link mass scale {scales}; "
                f"friction f_v = {b.f_v:g}, f_s = {b.f_s:g}")

    rows = [
        ["impedance M_d, B_d, K_d (eq. 12)", f"{imp.M_d:g} kg, {imp.B_d:g} N s/m, {imp.K_d:g} N/m",
         f"= {imp.M_d / 1e3:g} N s^2/mm, {imp.B_d / 1e3:g} N s/mm, {imp.K_d / 1e3:g} N/mm (ERRATA E7, P2)"],
        ["Lambda (eqs. 15, 17)", f"{sm.Lambda:g} 1/s", "ERRATA E5"],
        ["reaching law (eqs. 18-19)", f"eps = {p.eps:g}, alpha1 = {p.alpha1:g}, alpha2 = {p.alpha2:g}, mu = {p.mu:g}, "
         f"phi = {p.phi:g}, k1 = {p.k1:g}, beta1 = {p.beta1:g}, k2 = {p.k2:g}, beta2 = {p.beta2:g}; power law alpha "
         f"= {p.power_alpha:g}", f"nfal {p.nfal_variant}, k2 term {'as printed' if p.literal_k2 else 'with sign(s)'} "
         "(ERRATA S1, S2)"],
        ["unit reading of the law", f"units: {sm.units}, reaching_scale: {sm.reaching_scale}",
         "s in mm/s, output in N (ERRATA R1)" if sm.units == "mm" else "s in m/s, output in N (SI)"],
        ["K_fp (eq. 25)", f"{fl.K_fp:g}", "not in the paper: a project choice (ERRATA R5)"],
        ["selection and mixing (eq. 26)", sel, "ERRATA R3, P4"],
        ["force sensor filter", filt, "ERRATA R4"],
        ["disturbance f_dis", dist, "N or N m per joint (ERRATA E6, R4)"],
        ["plan", plan, "ERRATA E4, R6"],
        ["plant (simulated)", body(s.plant) + f"; boom {s.plant.boom.model}", "truth"],
        ["controller_model (believed)", body(s.controller_model), "every controller's model"],
        ["baselines omega_n", f"{s.baselines.omega_n:g} rad/s", "computed_torque, impedance"],
        ["time step, duration, seed", f"{1e3 * s.time_step:g} ms, {s.duration:g} s, {s.seed}",
         "plant step = controller period"],
    ]
    return ["## Key parameters", "", "Read from the scenario that ran (`scenario.yaml` holds every field).", "",
            _md_table(["parameter", "value", "unit, reading"], rows), ""]


def _plan_md(results: dict) -> list[str]:
    check = next((r.plan_check for r in results.values() if r.plan_check), None)
    if check is None:
        return ["## The plan against the joint limits", "", "The plan was not checked (no plan_check in the results).", ""]
    vel, eff = np.asarray(check["velocity_ratio"]), np.asarray(check["effort_ratio"])
    iv, ie = int(np.argmax(vel)), int(np.argmax(eff))
    peak = (f"peak speed {100 * vel[iv]:.1f} % of its limit ({JOINT_NAMES[iv]}), peak effort {100 * eff[ie]:.1f} % "
            f"({JOINT_NAMES[ie]}; the nominal model's inverse dynamics along the plan)")
    if check["feasible"]:
        text = f"The plan is within the joint velocity and effort limits: {peak}."
    else:
        text = ("The plan exceeds the joint limits (Drake does not enforce velocity limits, so the run went ahead): "
                + "; ".join(check["messages"]) + f". {peak}.")
    return ["## The plan against the joint limits", "", text + " (ERRATA R6)", ""]


def _lyapunov_md(results: dict) -> list[str]:
    runs = {n: r for n, r in results.items() if n in SLIDING_MODE and r.lyapunov}
    lines = ["## Bound (40) on the logs", ""]
    if not runs:
        return lines + ["No sliding-mode run, so bound (40) is not checked.", ""]
    unit = next(iter(runs.values())).units.get("V", ("",))[0]
    s_unit = "mm/s" if unit == "N mm" else "m/s"
    rows, words = [], []
    for n, r in runs.items():
        ly = r.lyapunov
        informative = ly["tightness"] >= INFORMATIVE
        rows.append([n, f"{ly['V_max_after_1s']:.3g}", f"{ly['bound']:.3g}", f"{ly['bound_n_axes']:.3g}",
                     "yes" if ly["holds"] else "no", "yes" if ly["holds_n_axes"] else "no", f"{ly['tightness']:.2g}",
                     f"{ly['lambda']:.3g}", f"{ly['s_bound']:.3g}"])
        words.append(f"- {n}: max V after 1 s is {ly['V_max_after_1s']:.3g} {unit} against the bound {ly['bound']:.3g} "
                     f"{unit} ({'holds' if ly['holds'] else 'violated'}; n-axes bound {ly['bound_n_axes']:.3g}: "
                     f"{'holds' if ly['holds_n_axes'] else 'violated'}); V_max / bound = {ly['tightness']:.2g}, so the "
                     + ("bound is informative." if informative else
                        f"bound is not informative (far below: a bound that is {1 / max(ly['tightness'], 1e-300):.2g} "
                        f"times the measured V says nothing about this run; informative from {INFORMATIVE:g})."))
    return lines + [
        "V(t) = 1/2 s^T D_x s on the controllers' model, in the law's units, against eps sigma phi / (2 lambda) with "
        "lambda = lambda_min(K) / lambda_max(D_x), K = k1 + k2 (ERRATA S5-S7); the n-axes bound is n times it.", "",
        _md_table(["controller", f"max V after 1 s [{unit}]", f"bound (40) [{unit}]", f"n-axes bound [{unit}]", "holds",
                   "holds (n axes)", "V_max / bound", "lambda [1/s]", f"implied max abs(s) [{s_unit}]"], rows),
        ""] + words + [""]


def _ablation_md(out: Path) -> list[str]:
    """A compact table of ``heavyarm ablation``'s result beside the report (``out.parent / "ablation"``)."""
    path = Path(out).parent / "ablation" / "ablation.json"
    lines = ["## Interpretation ablation", ""]
    if not path.is_file():
        return lines + ["No ablation beside this report: `heavyarm ablation` writes one (into "
                        f"`{Path(out).parent.name}/ablation/`), from the first reading to this one, one interpretation "
                        "at a time.", ""]
    try:
        rows = json.loads(path.read_text())
        shown = [c for c in ("ipsmc", "power", "sign") if c in rows[0]["runs"]]
        table = []
        for r in rows:
            cells = []
            for c in shown:
                m = r["runs"][c]
                tv = sum(x["tv_per_s"] for x in m["chattering"].values()) / 1e3
                cells.append(f"{1e3 * m['tracking']['y']['rms']:.3g} / {tv:.4g}" if m["success"] else "diverged")
            table.append([r["label"], r["reading"]] + cells)
    except (ValueError, KeyError, IndexError, TypeError) as exc:
        return lines + [f"`{path}` could not be read ({type(exc).__name__}: {exc}); `heavyarm ablation` rewrites it.", ""]
    return lines + [
        "From the project's first reading (`paper_si`) one interpretation at a time, each on top of the previous ones; "
        "every controller per step in [ablation/ablation.md](../ablation/ablation.md). Y RMS over the run [mm] / "
        "summed actuator TV [kN/s]:", "",
        _md_table(["step", "reading"] + [f"{c} Y RMS / TV" for c in shown], table), ""]


def _paper_results_md(results: dict, scenario: Scenario, metrics: dict, out: Path, diverged: list) -> list[str]:
    """The results of a paper scenario: the tracking table, the paper's claims, bound (40), the residual
    vibration and the ablation beside the report."""
    claims, words = claims_table(metrics)
    first = results[next(iter(results))]
    step = float(np.max(np.linalg.norm(np.diff(first["x_r"][:, :3], axis=0), axis=1))) if len(first.t) > 1 else 0.0
    md = ["## Results", "", _md_table(HEAD, _headline(metrics)), "",
           "Definitions: RMS and maximum of the error over the run and after 4 s (the regime the paper "
           f"discusses); 'HF share' is the mean over the six actuators of the share of signal power above "
           f"{HF_CUTOFF:g} Hz (linearly detrended, t >= 1 s); 'TV' the summed total variation per second of the "
           "actuator forces (N/s and N m/s); improvement of A over B = 100 (RMS_B - RMS_A) / RMS_B.", ""]
    if diverged:
        md += ["## Runs that diverged", ""] + diverged + [""]
    md += ["## The paper's claims beside the simulation", "",
           _md_table(["paper's claim", "measured (ipsmc)", "against sign and power (RMS after 4 s)", "verdict"],
                     claims), "",
           f"No percentage is given when both errors are below {1e3 * ERROR_FLOOR:g} mm: that is 1/100 of the "
           "smallest error the paper reports (Z within 1 cm), and a ranking below it would rest on differences far "
           f"smaller than one step of the sampled plan (the tool moves up to {1e3 * step:.3g} mm per "
           f"{scenario.time_step * 1e3:g} ms step here) and than anything the paper's experiment could resolve; "
           "so the report does not turn them into percentages.", ""]
    md += words + [""]
    md += _lyapunov_md(results) + _vibration_md(metrics) + _ablation_md(out)
    return md


def write_report(results: dict, scenario: Scenario, out: Path) -> None:
    """Writes every output into a temporary sibling of ``out`` and swaps it into place (see ``output``).

    Args:
        results: {controller: RunResult} of one scenario.
        scenario: the scenario that ran (written as scenario.yaml).
        out: the report folder: new or an earlier heavyarm report (OutputError otherwise, before anything
            is written).
    Returns:
        None; ``out`` then holds report.md, report.html, figures/, metrics, series and playback.html.
    """
    out = Path(out)
    staging = Staging(out, make_parent=True)
    tmp = staging.path
    try:
        for name, r in results.items():
            save_series(r, tmp / f"series_{name}.npz")
        metrics = {name: r.metrics for name, r in results.items()}
        (tmp / "metrics.json").write_text(json.dumps({n: m.to_dict() for n, m in metrics.items()},
                                                     indent=1, sort_keys=True))
        with open(tmp / "metrics.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["controller", "success", "axis", "rms_m", "max_m", "final_m", "rms_after_4s_m",
                        "max_after_4s_m", "chattering_index", "force_error_rms_N", "saturation_share"])
            nan = float("nan")
            for name, m in metrics.items():
                for ax in AXES:
                    tr, late = m.tracking[ax], m.tracking_after_4s[ax]
                    w.writerow([name, m.success, ax, tr.rms, tr.max, tr.final, late.rms if late else nan,
                                late.max if late else nan, m.chattering_index,
                                m.force_error.rms_norm if m.force_error else nan, m.saturation_share])
        (tmp / "scenario.yaml").write_text(dump_scenario(scenario))
        place = place_report.is_contact_run(results)
        if place:
            cms = place_report.all_contact_metrics(results)
            place_report.write_metrics(cms, tmp)
        figs = (place_report.figures(results, tmp / "figures") if place else []) + \
            _figures(results, scenario, tmp / "figures", place_report.PAPER_FIGURES_LEFT_OUT if place else ())
        fps = place_report.PLAYBACK_FPS if place else FPS
        playback_size = write_static_html(results, tmp / "playback.html", fps, place_report.bed_of(scenario))
        diverged = [f"- **{n}** diverged: {m.message}." for n, m in metrics.items() if not m.success]
        first = results[next(iter(results))]
        md = [f"# heavyarm: {scenario.name}", "", scenario.description.strip(), "",
              _provenance_line(provenance()), "",
              f"Simulated {first.t[-1]:.2f} s on a discrete MultibodyPlant (time step "
              f"{scenario.time_step * 1e3:g} ms, SAP), every controller on the same plant, plan, disturbance and seed "
              f"({scenario.seed}). Errors are x_r - x_e of the tool point (frame T) against the planned reference.", "",
              _colors_line(results), ""]
        md += _controllers_md(scenario, results, out) + _parameters_md(scenario) + _plan_md(results)
        if place:       # a contact task: the force metrics instead of the paper's tracking claims
            md += place_report.place_md(results, scenario, out, cms)
            md += ["## Position tracking", "", "The tool's tracking of the plan over the whole run (in contact the "
                   "plan's z is not the goal: the force is).", "", _md_table(HEAD, _headline(metrics)), ""]
            md += (["## Runs that diverged", ""] + diverged + [""]) if diverged else []
        else:
            md += _paper_results_md(results, scenario, metrics, out, diverged)
        md += ["## Playback", "",
               f"[playback.html](playback.html): every arm replaying its run side by side in Meshcat "
               f"({fps:g} frames per second, {playback_size / 1e6:.1f} MB, opens offline; Open Controls > "
               "Animations to play, pause and scrub). From the front arm back, 7 m apart: "
               f"{', '.join(f'{n} ({COLOR_NAMES.get(color_of(n), color_of(n))})' for n in results)}; each arm's "
               "orange parts are painted in its controller's colour. Black lines: the planned tool path; coloured: each "
               "controller's actual path."
               + (f" The flexible boom's bending is drawn {BEND_SCALE:g} times larger than simulated, so that "
                  "centimetres of sag show on a 22 m boom." if any("plant_state" in r.signals for r in results.values())
                  else "") + (" " + place_report.PLAYBACK_NOTE if place else ""), ""]
        md += ["## Figures", ""] + [f"![{c}](figures/{n})\n\n{c}\n" for n, c in figs]
        md += ["## Files", "", "`metrics.json`, `metrics.csv`, "
               + ("`contact_metrics.json`, `contact_metrics.csv` (the force metrics), " if place else "")
               + "`series_<controller>.npz` (every logged signal, rows = samples), `scenario.yaml` (exactly what ran), "
               "`playback.html`."]
        (tmp / "report.md").write_text("\n".join(md) + "\n")
        (tmp / "report.html").write_text(_html("\n".join(md), tmp))
        staging.commit()
    except BaseException:
        staging.abort()
        raise


def _inline(text: str) -> str:
    """Escaped text with markdown's [links](href) and `code` spans."""
    import html
    import re
    out = html.escape(text)
    out = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', out)
    out = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)
    out = re.sub(r"`(#[0-9A-Fa-f]{6})`", r'<span style="display:inline-block;width:.9em;height:.9em;'
                 r'vertical-align:middle;background:\1"></span> <code>\1</code>', out)   # a colour: its swatch
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", out)


def _html(md: str, folder: Path) -> str:
    """A minimal offline rendering of the report: tables, headings, lists, links, images inlined as base64."""
    import html
    body, table = [], []

    def flush_table():
        if table:
            rows = [r for r in table if not set(r.replace("|", "").strip()) <= {"-"}]
            cells = [[_inline(c.strip()) for c in r.strip().strip("|").split("|")] for r in rows]
            body.append("<table><tr>" + "".join(f"<th>{c}</th>" for c in cells[0]) + "</tr>"
                        + "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in cells[1:])
                        + "</table>")
            table.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            table.append(line)
            continue
        flush_table()
        if line.startswith("!["):
            src = line[line.rindex("](") + 2:line.rindex(")")]
            data = base64.b64encode((folder / src).read_bytes()).decode()
            body.append(f'<p><img src="data:image/png;base64,{data}" alt="{html.escape(src)}" style="max-width:100%"></p>')
        elif line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            body.append(f"<h{level}>{html.escape(line.lstrip('#').strip())}</h{level}>")
        elif line.startswith("- "):
            body.append(f"<li>{_inline(line[2:])}</li>")
        elif line.strip():
            body.append(f"<p>{_inline(line)}</p>")
    flush_table()
    style = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
             "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #bbb;padding:3px 6px}")
    return f"<!doctype html><html><head><meta charset='utf-8'><title>heavyarm report</title><style>{style}</style></head><body>{''.join(body)}</body></html>\n"


def compare(scenario: Scenario, out: Path, controllers, progress=None, duration: float | None = None):
    """Runs every controller on ``scenario`` and writes the report to ``out``.

    Args:
        scenario: the scenario; controllers: names from ``recipe.figure5.CONTROLLERS``;
        progress: None or ``progress(controller, t, T)``; duration: overrides the scenario's [s].
    Returns:
        {controller: RunResult}.
    """
    if duration is not None:    # the report's scenario.yaml must say what ran
        scenario = dataclasses.replace(scenario, duration=duration)
    results = {}
    for c in controllers:
        results[c] = simulate(scenario, c, progress=progress)
    write_report(results, scenario, out)
    return results


def summary_table(results: dict) -> str:
    """A plain-text table of {controller: RunResult} for the terminal."""
    rows = _headline({n: r.metrics for n, r in results.items()})
    head = ["controller", "status", "RMS X", "RMS Y", "RMS Z [mm]", "HF share", "RTF"]
    lines = [f"{head[0]:<16}{head[1]:<10}{head[2]:>10}{head[3]:>10}{head[4]:>12}{head[5]:>10}{head[6]:>8}"]
    for (name, r), row in zip(results.items(), rows):
        st = "ok" if r.success else "DIVERGED"
        lines.append(f"{name:<16}{st:<10}{row[2]:>10}{row[3]:>10}{row[4]:>12}{row[8]:>10}{r.realtime_factor:>8.2f}")
    if place_report.is_contact_run(results):
        lines += ["", place_report.summary(results)]
    return "\n".join(lines)


def recompute_metrics(folder: Path) -> dict:
    """Metrics recomputed from the saved series of a report folder (for checking metrics.json)."""
    stored = json.loads((Path(folder) / "metrics.json").read_text())
    out = {}
    for name, m in stored.items():
        r = load_series(Path(folder) / f"series_{name}.npz")
        r.success, r.message = m["success"], m["message"]
        out[name] = compute_metrics(r).to_dict()
    return out
