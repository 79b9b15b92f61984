"""An interactive 3-D view of a spatial motion, in HTML that needs nothing but itself.

``write_view(motion, "view.html")`` writes a standalone page; :func:`fragment` gives the same view
as a ``<figure>`` to place in another page (the report, :func:`uvms.report.page.build_report`'s
``spatial``). The view is a ``<canvas>`` drawn by a small hand-written script (``templates/
view3d.js``, inlined: no WebGL, no library, nothing fetched): the vehicle's box, the arm, the
desired path, the end effector's trace and the current, as line segments projected
orthographically or in perspective. Drag to orbit, wheel to zoom, the slider and the play button
move through the logged frames; buttons give the view from above and from starboard.

The data is embedded as JSON: per frame the box's 8 corners and the arm's points, and the end
effector's trace, in the earth frame (NED, metres, rounded to 0.1 mm), computed by
:func:`uvms.plots.motion.skeleton`. Depth is drawn downwards, as in :mod:`uvms.plots.spatial`.
"""

from __future__ import annotations

import json
import os
from importlib import resources
from pathlib import Path
from typing import Any

import markupsafe
import numpy as np

from uvms.plots.motion import EDGES, Motion, skeleton
from uvms.plots.video import check_options, frame_plan
from uvms.report.render import template, write_page

__all__ = ["MAX_FRAMES", "fragment", "page", "view_data", "write_view"]

MAX_FRAMES = 200
"""Most frames embedded by default (a 5 s motion at 20 fps is 101)."""
DIGITS = 4
"""Decimals of the embedded coordinates [m]: 0.1 mm."""
WIDTH, HEIGHT = 900, 560
"""The canvas [CSS px]."""
FRAGMENT = "view3d.html.j2"
PAGE = "view3d_page.html.j2"
SCRIPT = "view3d.js"


def _round(a: Any) -> Any:
    return np.round(np.asarray(a, dtype=np.float64), DIGITS).tolist()


def view_data(
    motion: Motion, fps: int = 20, speed: float = 1.0, max_frames: int = MAX_FRAMES
) -> dict[str, Any]:
    """What the script draws, as JSON-ready values.

    Parameters
    ----------
    motion
        The motion.
    fps, speed, max_frames
        Frames per second of playback, simulated seconds per second, most frames: the rows
        embedded are :func:`uvms.plots.animation.frame_plan`'s.

    Returns
    -------
    dict
        ``title``; ``fps`` (playback rate); ``t`` (frame times [s]); ``box`` (per frame 8 corners
        × 3 [m]); ``edges`` (the box's 12 edges as corner pairs); ``arm`` (per frame the joint
        origins and the end effector × 3 [m]); ``trace`` (the end effector at each frame × 3 [m]);
        ``path`` (desired path × 3 [m], or None); ``current`` (3 [m/s]); ``mid`` and ``span``
        (centre [m] and half-size [m] of everything drawn).

    Raises
    ------
    ValueError
        If an option is invalid (:func:`uvms.plots.animation.check_options`).
    """
    check_options(fps, speed, max_frames)
    plan = frame_plan(motion.t, fps, speed, max_frames)
    rows = plan.rows
    s = skeleton(motion, rows)
    parts = [s.box.reshape(-1, 3), s.arm.reshape(-1, 3), motion.ee[rows]]
    if motion.path is not None:
        parts.append(motion.path)
    points = np.concatenate(parts)
    lo, hi = points.min(axis=0), points.max(axis=0)
    return {
        "title": motion.title,
        "fps": float(plan.fps),
        "t": _round(motion.t[rows]),
        "box": _round(s.box),
        "edges": [list(e) for e in EDGES],
        "arm": _round(s.arm),
        "trace": _round(motion.ee[rows]),
        "path": None if motion.path is None else _round(motion.path),
        "current": _round(motion.current),
        "mid": _round(0.5 * (lo + hi)),
        "span": float(max(0.5 * float(np.max(hi - lo)), 0.05)),
    }


def _script_json(data: dict[str, Any]) -> markupsafe.Markup:
    """``data`` as JSON safe inside a ``<script>``: ``<``, ``>`` and ``&`` as Unicode escapes."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False)
    text = text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    return markupsafe.Markup(text)  # escaped above for its place, a script


def script() -> str:
    """The renderer's source (``templates/view3d.js``)."""
    return resources.files("uvms.report").joinpath("templates", SCRIPT).read_text(encoding="utf-8")


def fragment(
    motion: Motion,
    element_id: str = "view3d",
    fps: int = 20,
    speed: float = 1.0,
    max_frames: int = MAX_FRAMES,
) -> markupsafe.Markup:
    """The interactive view as one ``<figure id=element_id>``, script and data inside it.

    Several can share a page (each script draws the figure it sits in). ``fps``, ``speed`` and
    ``max_frames`` as :func:`view_data`. Raises ``ValueError`` as :func:`view_data`, or if
    ``element_id`` is not letters, digits, ``-`` or ``_``.
    """
    if not (isinstance(element_id, str) and element_id and all(c.isalnum() or c in "-_" for c in element_id)):
        raise ValueError(f"element_id = {element_id!r}: must be letters, digits, '-' or '_'")
    data = view_data(motion, fps, speed, max_frames)
    text = template(FRAGMENT).render(
        id=element_id,
        title=motion.title,
        frames=len(data["t"]),
        width=WIDTH,
        height=HEIGHT,
        data=_script_json(data),
        script=markupsafe.Markup(script()),  # our own packaged source
    )
    return markupsafe.Markup(text)  # rendered with autoescape


def page(motion: Motion, fps: int = 20, speed: float = 1.0, max_frames: int = MAX_FRAMES) -> str:
    """A standalone HTML5 page holding :func:`fragment`: no link to anything outside it."""
    return template(PAGE).render(title=motion.title, view=fragment(motion, "view3d", fps, speed, max_frames))


def write_view(
    motion: Motion,
    path: str | os.PathLike[str],
    fps: int = 20,
    speed: float = 1.0,
    max_frames: int = MAX_FRAMES,
) -> Path:
    """Write :func:`page` at ``path`` (suffix ``.html``), atomically; return the path.

    Raises ``ValueError`` as :func:`fragment`, if the suffix is not ``.html`` or ``path`` is a
    directory.
    """
    out = Path(path)
    if out.is_dir():
        raise ValueError(f"{out}: is a directory; give the page's file name, e.g. {out / 'view.html'}")
    if out.suffix.lower() not in (".html", ".htm"):
        raise ValueError(f"{out}: the view is a web page; give a .html file")
    return write_page(out, page(motion, fps, speed, max_frames))
