"""Meshcat helpers: the real world and the imagined one (a ghost) in one browser scene."""

from __future__ import annotations

from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role

GHOST_OPACITY = 0.35


def add_visualizer(builder, query_object_port, meshcat, prefix: str, ghost: bool = False):
    """A MeshcatVisualizer of illustration geometry under ``/drake/<prefix>``.

    A ghost (the imagined world) keeps its scene across re-initialisations, or each new
    imagination would wipe it, and is drawn see-through.
    """
    params = MeshcatVisualizerParams(role=Role.kIllustration, prefix=prefix, delete_on_initialization_event=not ghost)
    visualizer = MeshcatVisualizer.AddToBuilder(builder, query_object_port, meshcat, params)
    if ghost:
        meshcat.SetProperty(f"/drake/{prefix}", "modulated_opacity", GHOST_OPACITY)
    return visualizer
