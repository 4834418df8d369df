"""Names and depths in the robot's trees: a frame's id by name, the joint holding a
velocity or configuration index, a joint's depth.

What rides which flexible link's tip is :class:`~flexlink.engine.augmented.AugmentedModel`'s.
"""

from __future__ import annotations

import numpy as np


def frame_id(model, frame, what: str = "frame") -> int:
    """Id of a frame given by name or id; a ValueError naming close names otherwise."""
    if isinstance(frame, int | np.integer) and not isinstance(frame, bool):
        if not 0 <= int(frame) < model.nframes:
            raise ValueError(f"{what} id {frame} is out of range (the model has {model.nframes})")
        return int(frame)
    if not isinstance(frame, str):
        raise ValueError(f"{what} must be a frame name or id, got {frame!r}")
    if not model.existFrame(frame):
        import difflib

        names = [f.name for f in model.frames]
        close = difflib.get_close_matches(frame, names, n=5, cutoff=0.4) or names[:8]
        raise ValueError(
            f"{what} {frame!r} does not exist in the model {model.name!r}; close names: "
            f"{', '.join(close)}"
        )
    return int(model.getFrameId(frame))


def joint_holding(model, index: int, kind: str = "v") -> int:
    """Id of the joint whose velocity (``kind="v"``) or configuration (``"q"``) indices
    hold ``index``; 0 (the universe) when none does."""
    for j in range(1, model.njoints):
        js = model.joints[j]
        start, size = (js.idx_v, js.nv) if kind == "v" else (js.idx_q, js.nq)
        if start <= index < start + size:
            return j
    return 0


def joint_depth(model, joint: int) -> int:
    """Number of joints from the universe to ``joint`` (its own included)."""
    depth = 0
    while joint != 0:
        joint = model.parents[joint]
        depth += 1
    return depth
