"""Meshcat playback of runs: the arms replay their logged joint trajectories in a Meshcat recording
(play, pause and scrub in the browser), with the planned tool path and each actual path as lines.

With several controllers the arms stand side by side, ``SPACING`` apart along base x, each its own
model instance named after its controller (toggle them in Meshcat's scene tree).  The replay sets the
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
from heavyarm.systems.kinematics import JOINT_NAMES

FPS = 20.0          # frames per second of the recording: 10 s of five arms is about 0.3 MB of frames
SPACING = 7.0       # m between arms along base x
LINE_COLORS = {"ipsmc": Rgba(0.85, 0.1, 0.1, 1), "power": Rgba(0.1, 0.45, 0.85, 1),
               "sign": Rgba(0.1, 0.65, 0.2, 1), "computed_torque": Rgba(0.5, 0.2, 0.7, 1),
               "impedance": Rgba(0.9, 0.5, 0.0, 1)}


def _scene(controllers):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    text = urdf_text()
    models = []
    for i, name in enumerate(controllers):
        (model,) = Parser(plant).AddModelsFromString(text.replace('<robot name="heavy_long_arm">',
                                                                  f'<robot name="{name}">'), "urdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", model),
                         RigidTransform([SPACING * i, 0.0, 0.0]))
        models.append(model)
    plant.Finalize()
    return builder, plant, scene_graph, models


def record(meshcat: Meshcat, results: dict, fps: float = FPS) -> None:
    """Loads the arms and lines into ``meshcat`` and publishes the replay as its recording."""
    controllers = list(results)
    builder, plant, scene_graph, models = _scene(controllers)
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
        meshcat.SetLine(f"/paths/{name}", np.ascontiguousarray(pts), 2.0, LINE_COLORS.get(name, Rgba(0.3, 0.3, 0.3, 1)))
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
        for js, r in zip(joints, results.values()):
            q = r["state"][min(k, len(r["state"]) - 1), :6]
            for joint, qi in zip(js, q):
                joint.set_translation(plant_ctx, qi) if hasattr(joint, "set_translation") else joint.set_angle(plant_ctx, qi)
        ctx.SetTime(float(tf))
        viz.ForcedPublish(viz_ctx)
    meshcat.StopRecording()
    meshcat.PublishRecording()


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
