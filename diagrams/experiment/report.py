"""``heavyarm compare``: every controller on one scenario, and the report a reader can trust."""
from __future__ import annotations

import base64
import dataclasses
import csv
import io
import json
import sys
from pathlib import Path

import numpy as np

from heavyarm.diagrams.experiment.metrics import AFTER, AXES, HF_CUTOFF, Metrics, compute_metrics, improvement
from heavyarm.diagrams.experiment.output import Staging
from heavyarm.diagrams.experiment.result import RunResult
from heavyarm.diagrams.experiment.scenario import Scenario, dump_scenario
from heavyarm.diagrams.experiment.simulation import simulate

CLAIMS = {   # section 4, for the proposed controller (errors in m)
    "x": ("X error 1-2 cm, tracking 30 % better", 0.02, 30.0),
    "y": ("Y error about 5 cm, 30-40 % better", 0.05, 30.0),
    "z": ("Z error within 1 cm", 0.01, None),
}


def save_series(result: RunResult, path: Path) -> None:
    """Every logged signal of ``result``, its sample times and actuator limits, as a compressed npz
    (plain arrays only: it loads without pickle)."""
    extra = {k: json.dumps(getattr(result, k)) for k in ("lyapunov", "plan_check", "plan_end")
             if getattr(result, k) is not None}
    labels = json.dumps({"columns": result.columns, "units": result.units})
    if result.velocity_limits is not None:
        extra["velocity_limits"] = result.velocity_limits
    np.savez_compressed(path, t=result.t, limits=result.limits, labels=labels, **extra, **result.signals)


def load_series(path: Path) -> RunResult:
    """A RunResult (signals, limits; no metrics) from a file of ``save_series``."""
    data = np.load(path, allow_pickle=False)
    meta = ("t", "limits", "labels", "lyapunov", "plan_check", "plan_end", "velocity_limits")
    extra = {k: json.loads(str(data[k])) for k in meta[3:6] if k in data.files}
    if "velocity_limits" in data.files:
        extra["velocity_limits"] = data["velocity_limits"]
    labels = json.loads(str(data["labels"]))
    signals = {k: data[k] for k in data.files if k not in meta}
    columns = {n: tuple(c) for n, c in labels["columns"].items()}
    units = {n: tuple(u) for n, u in labels["units"].items()}
    return RunResult("", Path(path).stem.replace("series_", ""), data["t"], signals, columns, units, data["limits"],
                     **extra)


def _figures(results: dict, scenario: Scenario, fig_dir: Path) -> list[tuple[str, str]]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig_dir.mkdir(parents=True, exist_ok=True)
    out = []
    first = next(iter(results.values()))
    t = first.t

    def save(fig, name, caption):
        fig.tight_layout()
        fig.savefig(fig_dir / name, dpi=90)
        plt.close(fig)
        out.append((name, caption))

    q_r = first["state_r"][::10, :6]
    fig, axs = plt.subplots(2, 3, figsize=(11, 5))
    names = ("q1 lift [m]", "q2 luff [deg]", "q3 slew [deg]", "q4 stage 1 [m]", "q5 stage 2 [m]", "q6 wrist [deg]")
    for i, ax in enumerate(axs.flat):
        k = 1.0 if i in (0, 3, 4) else 180 / np.pi
        ax.plot(t[::10], q_r[:, i] * k)
        ax.set_title(names[i], fontsize=9)
        ax.set_xlabel("t [s]", fontsize=8)
    save(fig, "fig07_joint_plan.png", "Figure 7: the joint plan.")

    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*first["x_r"][:, :3].T, "k--", label="reference x_r")
    for name, r in results.items():
        ax.plot(*r["x_e"][:, :3].T, label=name, lw=1)
    ax.set_xlabel("X [m]"); ax.set_ylabel("Y [m]"); ax.set_zlabel("Z [m]")
    ax.legend(fontsize=7)
    save(fig, "fig08_cartesian_path.png", "Figure 8: the tool point's path in the base frame.")

    for i, ax_name in enumerate(AXES):
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
        a1.plot(t, first["x_r"][:, i], "k--", lw=1.5, label="reference")
        for name, r in results.items():
            a1.plot(r.t, r["x_e"][:, i], lw=1, label=name)
            a2.plot(r.t, 1e3 * r.tracking_error(ax_name), lw=1, label=name)
        a1.set_ylabel(f"{ax_name.upper()} [m]"); a2.set_ylabel("error [mm]"); a2.set_xlabel("t [s]")
        a1.legend(fontsize=7, ncol=3)
        save(fig, f"fig{9 + i:02d}_{ax_name}_tracking.png",
             f"Figure {9 + i}: {ax_name.upper()} of the tool point, every controller, with its error x_r - x_e beneath.")

    fig, axs = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    for name, r in results.items():
        for j, ax in enumerate(axs.flat):
            ax.plot(r.t, r["tau"][:, j] / 1e3, lw=0.7, label=name)
    for j, ax in enumerate(axs.flat):
        ax.set_title(f"actuator {j + 1} [kN or kN m]", fontsize=9)
    axs[0, 0].legend(fontsize=7)
    save(fig, "fig12_control_forces.png", "Control forces of every actuator.")

    fig, axs = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    labels = ("s_x [m/s]", "s_y [m/s]", "s_z [m/s]", "s_theta_x [rad/s]", "s_theta_a [rad/s]", "s_sigma [m/s]")
    for name, r in results.items():
        if "s" in r:
            for j, ax in enumerate(axs.flat):
                ax.plot(r.t, r["s"][:, j], lw=0.7, label=name)
    for j, ax in enumerate(axs.flat):
        ax.set_title(labels[j], fontsize=9)
    axs[0, 0].legend(fontsize=7)
    save(fig, "fig13_sliding_variable.png", "The sliding variable s of the sliding-mode position loops.")

    fig, ax = plt.subplots(figsize=(9, 3.5))
    for name, r in results.items():
        ax.plot(r.t, r["F_d"][:, 2] - r["F_e"][:, 2], lw=0.7, label=name)
    ax.set_ylabel("F_d,z - F_e,z [N]"); ax.set_xlabel("t [s]"); ax.legend(fontsize=7)
    save(fig, "fig14_force_error.png", "Vertical force error at the payload weld.")

    if "ipsmc" in results:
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


def claims_table(metrics: dict) -> tuple[list[list[str]], list[str]]:
    """The paper's claims beside the measured metrics: (table rows, one sentence per claim)."""
    rows, words = [], []
    ours = metrics.get("ipsmc")
    if ours is None:
        return rows, ["The proposed controller (ipsmc) was not run, so the paper's claims are not checked."]
    for ax, (claim, bound, better) in CLAIMS.items():
        late = ours.tracking_after_4s[ax]
        err = late.max if late else ours.tracking[ax].max
        imp = {}
        for other in ("sign", "power"):
            if other in metrics and metrics[other].tracking_after_4s[ax] and late:
                imp[other] = improvement(late.rms, metrics[other].tracking_after_4s[ax].rms)
        imp_text = ", ".join(f"{v:+.1f} % vs {k}" for k, v in imp.items()) or "-"
        ok_err = err <= bound
        ok_imp = better is None or (imp and all(v >= better for v in imp.values()))
        verdict = "agrees" if ok_err and ok_imp else "does not agree"
        if not late:
            verdict = f"not evaluated (the run ends before the claim's window after {AFTER:g} s)"
        if not ours.success:
            verdict = "not reproduced (the run diverged)"
        if not late and ours.success:
            rows.append([claim, "-", "-", verdict])
            words.append(f"- {ax.upper()}: the paper claims {claim.lower()}; the run ends before {AFTER:g} s, "
                         f"so this claim is not evaluated.")
            continue
        rows.append([claim, f"{1e3 * err:.2f} mm max after 4 s", imp_text, verdict])
        words.append(f"- {ax.upper()}: the paper claims {claim.lower()}; the simulation gives a maximum error of "
                     f"{1e3 * err:.2f} mm after 4 s (bound {1e3 * bound:.0f} mm: {'within' if ok_err else 'outside'})"
                     + (f", and an RMS improvement after 4 s of {imp_text} (claimed >= {better:g} %: "
                        f"{'met' if ok_imp else 'not met'})" if better is not None else "") + f". Verdict: {verdict}.")
    return rows, words


def write_report(results: dict, scenario: Scenario, out: Path) -> None:
    """Writes every output into a temporary sibling of ``out`` and swaps it into place (see ``output``).

    ``out`` must be new or an earlier heavyarm report (OutputError otherwise, before anything is written).
    """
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
        figs = _figures(results, scenario, tmp / "figures")
        from heavyarm.diagrams.experiment.playback import FPS, write_static_html
        playback_size = write_static_html(results, tmp / "playback.html", FPS)
        claims, words = claims_table(metrics)
        diverged = [f"- **{n}** diverged: {m.message}." for n, m in metrics.items() if not m.success]
        md = [f"# heavyarm: {scenario.name}", "", scenario.description.strip(), "",
              f"Simulated {results[next(iter(results))].t[-1]:.2f} s on a discrete MultibodyPlant (time step "
              f"{scenario.time_step * 1e3:g} ms, SAP), every controller on the same plant, plan, disturbance and seed "
              f"({scenario.seed}). Errors are x_r - x_e of the tool point (frame T) against the planned reference.",
              "", "## Results", "", _md_table(HEAD, _headline(metrics)), "",
              "Definitions: RMS and maximum of the error over the run and after 4 s (the regime the paper "
              f"discusses); 'HF share' is the mean over the six actuators of the share of signal power above "
              f"{HF_CUTOFF:g} Hz (linearly detrended, t >= 1 s); 'TV' the summed total variation per second of the "
              "actuator forces (N/s and N m/s); improvement of A over B = 100 (RMS_B - RMS_A) / RMS_B.", ""]
        if diverged:
            md += ["## Runs that diverged", ""] + diverged + [""]
        md += ["## The paper's claims beside the simulation", "",
               _md_table(["paper's claim", "measured (ipsmc)", "improvement after 4 s", "verdict"], claims), ""]
        md += words + [""]
        md += ["## Playback", "",
               f"[playback.html](playback.html): every arm replaying its run side by side in Meshcat "
               f"({FPS:g} frames per second, {playback_size / 1e6:.1f} MB, opens offline; Open Controls > "
               "Animations to play, pause and scrub). From the front arm back, 7 m apart: "
               f"{', '.join(results)}. Black lines: the planned tool path; coloured: each controller's actual path.", ""]
        md += ["## Figures", ""] + [f"![{c}](figures/{n})\n\n{c}\n" for n, c in figs]
        md += ["## Files", "", "`metrics.json`, `metrics.csv`, `series_<controller>.npz` (every logged signal, "
               "rows = samples), `scenario.yaml` (exactly what ran), `playback.html`."]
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
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", out)


def _html(md: str, folder: Path) -> str:
    """A minimal offline rendering of the report: tables, headings, lists, links, images inlined as base64."""
    import html
    body, table = [], []

    def flush_table():
        if table:
            rows = [r for r in table if not set(r.replace("|", "").strip()) <= {"-"}]
            cells = [[html.escape(c.strip()) for c in r.strip().strip("|").split("|")] for r in rows]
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
