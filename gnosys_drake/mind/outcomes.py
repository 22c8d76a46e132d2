"""Imagined beside real (issue 12 item 4): for each step the robot acted, what its imagination
anticipated, what the physical world did, and their difference.

The imagined outcome is what the plan's step says will come of it, as the executive imagined
it from the scene as perceived: the stand a walk ends at (the spatial map's value field,
17.19/17.20), where a push leaves the ball (the pushing SMS's anticipation, 17.13), where a
drawn stick or a placed object ends, what the hand holds after a grasp, a release or a couple.
The physical outcome is read off the simulated world after the step, from the true poses
(``object_poses_true``: the report's side, never the Mind's). The difference is what β (17.11)
compares, in metres and degrees, so a reader sees where imagination and world parted.

Steps of a replan are recorded with their attempt's number; a step that failed carries the
failure's reason and the world as it was when it failed.
"""

from __future__ import annotations

import numpy as np

from ..world.ports import object_positions


def _r(value, digits: int = 4):
    return [round(float(v), digits) for v in value]


def imagined_outcome(step, kind: str | None = None) -> dict:
    """What the plan's step anticipates (its arguments, as the executive imagined them);
    ``kind`` is the step's object's type (a stick's grasp point is on the stick, not its
    middle, so it is not compared with where the stick lies)."""
    a = step.args
    if step.skill == "move":
        return {"base": _r(a["to"])}
    if step.skill in ("grasp", "reach"):
        held = step.object if step.skill == "grasp" else None
        return {"held": held, ("grip_at" if kind == "stick" else "object_at"): _r(a["at"])}
    if step.skill == "push" and "draw_to" in a:
        return {"held": a["with"], "object_at": _r(a["draw_to"])}
    if step.skill == "push":
        out = {"held": a["with"]}
        if "anticipated_x" in a:
            out["object_x"] = round(float(a["anticipated_x"]), 4)
        if a.get("to_end") is not None:
            out["end"] = int(a["to_end"])
        return out
    if step.skill == "place":
        return {"held": step.object, "object_at": _r(a["at"])}
    if step.skill == "regrasp":  # the stick laid down turned, the hand empty
        return {"base": _r(a["stand"]), "held": None, "object_at": _r(a["at"])}
    if step.skill == "drag":  # the stick dragged nearer, the hand empty, the base where it was
        return {"held": None, "object_at": _r(a["at"])}
    if step.skill == "release":
        return {"held": None}
    if step.skill == "couple":
        return {"held": f"{step.object}+{a['with']}"}
    return {}


def physical_outcome(step, names, true_object_poses, base_pose, held, joined_tools) -> dict:
    """What the world did: the base's pose, what the hand holds (a coupled tool by its
    joined name), and the true place of the step's object."""
    out = {"base": _r(base_pose)}
    in_hand = next((tool for tool, (part, _) in joined_tools.items() if part == held), held)
    out["held"] = in_hand
    if step.object is not None and step.object in names:
        xyz = object_positions(true_object_poses)[names.index(step.object)]
        out["object_at"] = _r(xyz)
        out["object_x"] = round(float(xyz[0]), 4)
    return out


def difference(imagined: dict, physical: dict) -> dict:
    """Imagined minus real, where both say something: distances in metres, the heading in
    degrees, and whether the hand holds what was imagined."""
    out = {}
    if "base" in imagined:
        a, b = np.asarray(imagined["base"]), np.asarray(physical["base"])
        out["base_m"] = round(float(np.hypot(*(a[:2] - b[:2]))), 4)
        out["heading_deg"] = round(float(np.rad2deg(abs((a[2] - b[2] + np.pi) % (2 * np.pi) - np.pi))), 2)
    if "object_at" in imagined and "object_at" in physical:
        a, b = np.asarray(imagined["object_at"]), np.asarray(physical["object_at"])
        out["object_m"] = round(float(np.hypot(*(a[:2] - b[:2]))), 4)  # on the floor plan: a lift is the plan's
    if "object_x" in imagined and "object_x" in physical:
        out["object_x_m"] = round(abs(imagined["object_x"] - physical["object_x"]), 4)
    if "held" in imagined:
        out["held_as_imagined"] = imagined["held"] == physical["held"]
    return out


def step_record(step, attempt: int, physical: dict, kind: str | None = None, failed: str | None = None) -> dict:
    """One row of the report's ``steps``: the step, its attempt, imagined, physical, difference."""
    imagined = imagined_outcome(step, kind)
    row = {"skill": step.skill, "object": step.object, "attempt": attempt}
    row.update(imagined=imagined, physical=physical, difference=difference(imagined, physical))
    if failed is not None:
        row["failed"] = failed
    return row
