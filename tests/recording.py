"""Test helper: the animation a Meshcat ``StaticHtml`` page plays, decoded (msgpack in base64)."""

from __future__ import annotations

import base64
import re

import msgpack
import numpy as np


def animation_tracks(html: str) -> dict[str, dict[str, list[tuple[float, np.ndarray]]]]:
    """path → track name (``.position``, ``.quaternion``, …) → [(seconds, value), …] of the
    page's recorded animation."""
    tracks: dict[str, dict[str, list]] = {}
    for block in re.finditer(r"base64,([A-Za-z0-9+/=]+)", html):
        raw = base64.b64decode(block.group(1))
        if b"set_animation" not in raw[:40]:
            continue
        message = msgpack.unpackb(raw, raw=False)
        for animation in message["animations"]:
            clip = animation["clip"]
            fps = float(clip["fps"])
            for track in clip["tracks"]:
                keys = [(k["time"] / fps, np.asarray(k["value"], float)) for k in track["keys"]]
                tracks.setdefault(animation["path"], {})[track["name"]] = keys
    return tracks
