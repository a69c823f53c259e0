"""Meshcat playback of runs: the arms replay their logged joint trajectories in a Meshcat recording
(play, pause and scrub in the browser), with the planned tool path and each actual path as lines.

With several controllers the arms stand side by side, ``SPACING`` apart along base x, each its own
model instance named after its controller (toggle them in Meshcat's scene tree) and painted in
its colour (``COLORS``, the same as in the report's figures).  The replay sets the
logged positions frame by frame; nothing is simulated again.
"""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Rgba, StartMeshcat
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from heavyarm.diagrams.experiment.output import write_html
from heavyarm.diagrams.recipe.plant import urdf_text
from heavyarm.urdf.generate_urdf import FLEXIBLE_URDF
from heavyarm.systems.kinematics import JOINT_NAMES

FPS = 20.0          # frames per second of the recording: 10 s of five arms is about 0.3 MB of frames
SPACING = 7.0       # m between arms along base x
# One colour per controller, the same in every figure of the report and in the playback (Okabe-Ito's
# colour-blind-safe palette).  The proposed controller keeps the URDF's own orange.
COLORS = {"ipsmc": "#E69F00", "power": "#0072B2", "sign": "#009E73", "computed_torque": "#CC79A7",
          "impedance": "#56B4E9"}
COLOR_NAMES = {"#E69F00": "orange", "#0072B2": "blue", "#009E73": "green", "#CC79A7": "purple",
               "#56B4E9": "sky blue"}
OTHER_COLOR = "#555555"         # a controller without an entry in COLORS
ARM_PAINT = '<color rgba="0.95 0.65 0.1 1"/>'   # the URDF's orange parts: lift carriage, luff head, slew head


def color_of(controller: str) -> str:
    """The hex colour of ``controller`` in every figure and in the playback."""
    return COLORS.get(controller, OTHER_COLOR)


def rgba_of(controller: str, alpha: float = 1.0) -> Rgba:
    """``color_of(controller)`` as a Meshcat Rgba."""
    h = color_of(controller).lstrip("#")
    return Rgba(*(int(h[i:i + 2], 16) / 255 for i in (0, 2, 4)), alpha)


def painted_urdf(controller: str, text: str | None = None) -> str:
    """The arm's URDF as the model instance ``controller``: the robot renamed after it and its orange
    parts (``ARM_PAINT``) painted in its colour, so each arm in the playback says whose run it replays."""
    text = urdf_text() if text is None else text
    if ARM_PAINT not in text:
        raise ValueError("the URDF has no orange paint to recolour (ARM_PAINT changed?)")
    c = rgba_of(controller)
    paint = f'<color rgba="{c.r():.4g} {c.g():.4g} {c.b():.4g} 1"/>'
    return text.replace('<robot name="heavy_long_arm">', f'<robot name="{controller}">').replace(ARM_PAINT, paint)


BEND_SCALE = 10.0   # the flexible boom's bending angles are drawn this many times larger (stated in the report)


def _scene(controllers, flexible=()):
    """The arms side by side; those in ``flexible`` from the flexible boom's URDF (its segments bend)."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    text, flex_text = urdf_text(), None
    models = []
    for i, name in enumerate(controllers):
        if name in flexible:
            flex_text = flex_text or urdf_text(path=FLEXIBLE_URDF)
        (model,) = Parser(plant).AddModelsFromString(painted_urdf(name, flex_text if name in flexible else text),
                                                     "urdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", model),
                         RigidTransform([SPACING * i, 0.0, 0.0]))
        models.append(model)
    plant.Finalize()
    return builder, plant, scene_graph, models


def record(meshcat: Meshcat, results: dict, fps: float = FPS) -> None:
    """Loads the arms and lines into ``meshcat`` and publishes the replay as its recording."""
    controllers = list(results)
    flexible = [c for c, r in results.items() if "plant_state" in r.signals]
    builder, plant, scene_graph, models = _scene(controllers, flexible)
    viz = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                         MeshcatVisualizerParams(publish_period=1.0 / fps))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    plant_ctx = plant.GetMyMutableContextFromRoot(ctx)
    viz_ctx = viz.GetMyContextFromRoot(ctx)
    joints = [[plant.GetJointByName(j, m) for j in JOINT_NAMES] for m in models]

    first = results[controllers[0]]
    meshcat.SetLine("/paths/reference", np.ascontiguousarray(first["x_r"][::10, :3].T), 3.0,
                    Rgba(0, 0, 0, 1))
    for i, (name, r) in enumerate(results.items()):
        pts = r["x_e"][::10, :3].T + np.array([[SPACING * i], [0.0], [0.0]])
        meshcat.SetLine(f"/paths/{name}", np.ascontiguousarray(pts), 2.0, rgba_of(name))
        if i:
            ref = first["x_r"][::10, :3].T + np.array([[SPACING * i], [0.0], [0.0]])
            meshcat.SetLine(f"/paths/reference_{name}", np.ascontiguousarray(ref), 3.0, Rgba(0, 0, 0, 1))
    meshcat.SetCameraPose(np.array([SPACING * len(controllers) / 2 - 14.0, -12.0, 16.0]),
                          np.array([SPACING * (len(controllers) - 1) / 2, 11.0, 0.0]))

    t = first.t
    frames = np.arange(0.0, t[-1] + 1e-9, 1.0 / fps)
    index = np.minimum(np.searchsorted(t, frames - 1e-9), len(t) - 1)
    meshcat.StartRecording(frames_per_second=fps, set_visualizations_while_recording=False)
    for k, tf in zip(index, frames):
        for js, model, (name, r) in zip(joints, models, results.items()):
            if name in flexible:        # every position of the bent boom, its bending drawn BEND_SCALE x
                x = r["plant_state"][min(k, len(r["plant_state"]) - 1)]
                nq = plant.num_positions(model)
                plant.SetPositions(plant_ctx, model, _exaggerated(plant, model, x[:nq]))
                continue
            q = r["state"][min(k, len(r["state"]) - 1), :6]
            for joint, qi in zip(js, q):
                joint.set_translation(plant_ctx, qi) if hasattr(joint, "set_translation") else joint.set_angle(plant_ctx, qi)
        ctx.SetTime(float(tf))
        viz.ForcedPublish(viz_ctx)
    meshcat.StopRecording()
    meshcat.PublishRecording()


def _exaggerated(plant, model, q) -> np.ndarray:
    """The flexible arm's positions ``q`` (the model instance's own order) with its bending angles
    (the ``bend*`` joints) times BEND_SCALE."""
    q = np.array(q, dtype=float)
    joints = [plant.get_joint(i) for i in plant.GetJointIndices(model)]
    first = min(j.position_start() for j in joints if j.num_positions())
    for j in joints:
        if j.name().startswith("bend"):
            q[j.position_start() - first] *= BEND_SCALE
    return q


def write_static_html(results: dict, path: Path, fps: float = FPS) -> int:
    """Writes a self-contained recording (Meshcat.StaticHtml) to ``path`` atomically; returns its size."""
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)    # no "Meshcat listening" line: this Meshcat serves nobody
    try:
        meshcat = StartMeshcat()
    finally:
        drake_log.setLevel(level)
    try:
        record(meshcat, results, fps)
        html = meshcat.StaticHtml()
    finally:
        meshcat.Delete()
    path = write_html(path, html)   # new or our own file only, atomically (output.py)
    return path.stat().st_size
