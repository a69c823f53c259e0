"""``heavyarm ablation``: what each reading of the paper does (issue 11 item 2).

Starts from the project's first reading (``paper_si``: the sliding-mode law in SI, the payload out of
the position loop, the selection on joints, the literal sign(qdot), no sensor filter, the 8 s plan)
and applies one interpretation at a time, cumulatively, until the faithful ``paper`` reading (the
earlier paper reading of issues 11-19 on the way, then the timing fix and the readings T2, T3 of
issue 20); then two sensitivity rows on top of it (Lambda = 40; force control along z always).  Every controller runs at every step on
the same plant, plan, disturbance and seed.
"""
from __future__ import annotations

import json

from heavyarm.diagrams.run.metrics import AXES
from heavyarm.diagrams.scenario import load_scenario
from heavyarm.diagrams.run.simulation import simulate
from heavyarm.diagrams.recipe.figure5 import CONTROLLERS

# (label, the docs/errata.md reading it applies, overrides added to the previous step)
STEPS = (
    ("first reading (paper_si): SI law, payload out of the position model, joint selection", "P4",
     {}),
    ("+ payload in every model (task-space additive: position feedback on every axis)", "R2",
     {"force.mixing": "task_additive"}),
    ("+ task-space selection (force control along z)", "R3",
     {"force.mixing": "task"}),
    ("+ the law in the paper's N-mm-s units", "R1",
     {"sliding_mode.units": "mm"}),
    ("+ smooth sign in f_dis and a 50 Hz force-sensor filter", "R4",
     {"disturbance.sign_form": "tanh", "force.sensor_filter": 0.00318}),
    ("+ the plan inside the velocity limits (8.25 s): the earlier paper reading", "R6",
     {"trajectory.plan_duration": 8.25}),
    ("+ the plan sample of the state each loop reads (the one-period lag removed)", "timing",
     {"reference_timing": "same_instant"}),
    ("+ force control engaged at contact only (free motion position-controlled)", "T2",
     {"force.engage": "contact"}),
    ("+ the reaching law on the rotations at the tool's lever = paper", "T3",
     {"sliding_mode.rotation": "lever"}),
    ("paper with Lambda = 40 (paper_tuned, the A = 40 reading)", "T1",
     {"sliding_mode.Lambda": 40.0}),
    ("paper with z force-controlled also in free space (paper_always_force, the earlier selection)", "T2",
     {"sliding_mode.Lambda": 1e-4, "force.engage": "always"}),
)


def run_ablation(controllers=CONTROLLERS, duration: float | None = None, progress=None) -> list[dict]:
    """Every step of ``STEPS`` for every controller.

    Args:
        controllers: the controllers to run; duration: overrides the scenarios' duration [s];
        progress: None or ``progress(controller, t, T)``.
    Returns:
        One dict per step: label, reading, overrides (cumulative) and {controller: metrics dict}.
    """
    rows, overrides = [], {}
    for label, reading, step in STEPS:
        overrides = {**overrides, **step}
        extra = {} if duration is None else {"duration": duration}
        scenario = load_scenario("paper_si", overrides={**overrides, **extra})
        runs = {c: simulate(scenario, c, progress=progress).metrics.to_dict() for c in controllers}
        rows.append({"label": label, "reading": reading, "overrides": dict(overrides), "runs": runs})
    return rows


def ablation_md(rows: list[dict]) -> str:
    """The ablation as a markdown report: one table per controller group, errors and chattering."""
    controllers = list(rows[0]["runs"])
    lines = ["# heavyarm: interpretation ablation", "",
             "From the project's first reading of the paper (`paper_si`) one interpretation is applied at a time, "
             "each on top of the previous ones, until the faithful `paper` reading; the last two rows are "
             "sensitivities on top of `paper`. The reading column names the section of `docs/errata.md` that argues "
             "the step. Every controller runs each step on the same plant, plan, disturbance and seed. RMS errors of "
             "the tool point over the run [mm]; TV = summed total variation of the actuator forces per second "
             "[kN/s]; HF = mean share of actuator power above 5 Hz (t >= 1 s).", ""]
    head = "| step | reading | " + " | ".join(f"{c} X / Y / Z [mm]" for c in controllers) + " |"
    lines += ["## Tracking", "", head, "|" + "---|" * (2 + len(controllers))]
    for r in rows:
        cells = []
        for c in controllers:
            m = r["runs"][c]
            cell = " / ".join(f"{1e3 * m['tracking'][a]['rms']:.3g}" for a in AXES)
            cells.append(cell if m["success"] else f"diverged ({m['message']})")
        lines.append(f"| {r['label']} | {r['reading']} | " + " | ".join(cells) + " |")
    lines += ["", "## Chattering", "",
              "| step | " + " | ".join(f"{c} TV [kN/s], HF" for c in controllers) + " |",
              "|" + "---|" * (1 + len(controllers))]
    for r in rows:
        cells = []
        for c in controllers:
            m = r["runs"][c]
            tv = sum(x["tv_per_s"] for x in m["chattering"].values()) / 1e3
            cells.append(f"{tv:.4g}, {m['chattering_index']:.3f}")
        lines.append(f"| {r['label']} | " + " | ".join(cells) + " |")
    lines += ["", "## Overrides of each step (cumulative, on `paper_si`)", ""]
    lines += [f"- {r['label']}: `{json.dumps(r['overrides'])}`" for r in rows]
    return "\n".join(lines) + "\n"


def write_ablation(rows: list[dict], out) -> None:
    """Writes ``ablation.md`` and ``ablation.json`` into the report folder ``out`` (new, or an earlier
    heavyarm report; replaced atomically, ``output.report_folder``)."""
    from heavyarm.diagrams.output import report_folder
    with report_folder(out, make_parent=True) as tmp:
        (tmp / "ablation.md").write_text(ablation_md(rows))
        (tmp / "ablation.json").write_text(json.dumps(rows, indent=1, sort_keys=True))
