"""The interactive 3-D view: its data, its page, a browser drawing it, the report's hook.

Its data is the model's kinematics, the page needs nothing outside itself, a browser draws it
without a console message, and the report shows it when given a motion.
"""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from tests.report.test_report import CHROMIUM, _browse, invoke, parse
from uvms.cli.model import register
from uvms.model.multibody import Multibody
from uvms.models import preset
from uvms.plots.motion import EDGES, Motion, released, skeleton
from uvms.report import build_report
from uvms.report.view3d import fragment, page, view_data, write_view

PRESET = "bluerov2-heavy-alpha"


@pytest.fixture(scope="module")
def motion() -> Motion:
    return released(preset(PRESET), seconds=1.0, dt=0.05)


class Tags(HTMLParser):
    """Every start tag with its attributes, and the text of each ``<script>``."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict[str, str]]] = []
        self.scripts: list[tuple[dict[str, str], str]] = []
        self._script: dict[str, str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        self.tags.append((tag, a))
        if tag == "script":
            self._script = a
            self.scripts.append((a, ""))

    def handle_endtag(self, tag: str) -> None:
        if tag == "script":
            self._script = None

    def handle_data(self, data: str) -> None:
        if self._script is not None:
            a, text = self.scripts[-1]
            self.scripts[-1] = (a, text + data)


def tags(text: str) -> Tags:
    found = Tags()
    found.feed(text)
    found.close()
    return found


def embedded(text: str) -> dict[str, object]:
    (data,) = [s for a, s in tags(text).scripts if a.get("type") == "application/json"]
    loaded: dict[str, object] = json.loads(data)
    return loaded


def test_the_data_is_the_models_kinematics_at_the_planned_frames(motion: Motion) -> None:
    data = view_data(motion, fps=10)
    rows = np.arange(0, 21, 2)  # every 0.1 s of the 0.05 s log
    np.testing.assert_allclose(data["t"], motion.t[rows], atol=1e-4)
    s = skeleton(motion, rows)
    np.testing.assert_allclose(data["box"], s.box, atol=6e-5)
    np.testing.assert_allclose(data["arm"], s.arm, atol=6e-5)
    model = Multibody(motion.spec)
    tips = [model.frame_position(motion.q[r], "end_effector") for r in rows]
    np.testing.assert_allclose(np.asarray(data["arm"])[:, -1], tips, atol=6e-5)
    np.testing.assert_allclose(data["trace"], tips, atol=6e-5)
    assert data["edges"] == [list(e) for e in EDGES]
    np.testing.assert_allclose(data["current"], [0.3, 0.1, 0.0])
    everything = np.concatenate([s.box.reshape(-1, 3), s.arm.reshape(-1, 3)])
    mid, span = np.asarray(data["mid"]), float(data["span"])  # type: ignore[arg-type]
    assert np.all(np.abs(everything - mid) <= span + 1e-4)  # the view frames all that is drawn
    assert data["fps"] == 10
    assert data["path"] is None


def test_the_page_is_self_contained_and_escapes_its_text(motion: Motion, tmp_path: Path) -> None:
    title = 'ROV </script><b>"&'
    titled = Motion(motion.spec, motion.t, motion.q, title=title, path=motion.ee[::4])
    text = write_view(titled, tmp_path / "v.html").read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    found = tags(text)
    for tag, attrs in found.tags:
        for name in ("src", "href", "action", "poster"):
            assert name not in attrs, f"<{tag} {name}=...>: the page must not load or link anything"
    for needle in ("http:", "https:", "//cdn", "import(", "fetch(", "XMLHttpRequest", "url("):
        assert needle not in text
    assert [t for t, _ in found.tags].count("script") == 2  # the data and the renderer, no more
    assert "<b>" not in text  # the title is text, not markup
    data = embedded(text)
    assert data["title"] == title
    assert len(data["path"]) == len(motion.ee[::4])  # type: ignore[arg-type]
    assert not parse(text).errors
    (renderer,) = [s for a, s in found.scripts if "type" not in a]
    assert 100 < len(renderer.splitlines()) < 400  # small and readable


def test_bad_options_are_refused(motion: Motion, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"the view is a web page; give a \.html file"):
        write_view(motion, tmp_path / "v.png")
    with pytest.raises(ValueError, match="is a directory"):
        write_view(motion, tmp_path)
    with pytest.raises(ValueError, match="max_frames = 0: must be a whole number >= 1"):
        page(motion, max_frames=0)
    with pytest.raises(ValueError, match="element_id = 'a b': must be letters"):
        fragment(motion, "a b")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
@pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on PATH: `apt-get install chromium` (make test does)"
)
def test_chromium_draws_the_model_without_a_console_message(motion: Motion, tmp_path: Path) -> None:
    view = write_view(motion, tmp_path / "v.html")
    shot = tmp_path / "v.png"
    _browse(tmp_path / "profile-shot", f"--screenshot={shot}", view.as_uri())  # no console line
    dom = _browse(tmp_path / "profile-dom", "--dump-dom", view.as_uri()).stdout
    figure = re.search(r"<figure[^>]*>", dom)
    assert figure is not None
    drawn = dict(re.findall(r'(data-[a-z]+)="([^"]*)"', figure.group(0)))
    frames = len(view_data(motion)["t"])  # type: ignore[arg-type]
    assert drawn["data-frame"] == str(frames - 1)  # the script ran to its end and drew the last frame
    # floor grid 18, triad 3, current 1, trace frames - 1, box 12, arm 4 segments
    assert int(drawn["data-segments"]) == 18 + 3 + 1 + (frames - 1) + 12 + 4
    assert "t = 1.00 s" in dom  # the time beside the slider
    image = matplotlib.image.imread(shot)[..., :3]
    canvas = image[60:620, 30:940]  # the canvas, below the heading
    for colour, least in (("#0072B2", 40), ("#D55E00", 40), ("#555555", 40)):
        rgb = np.array([int(colour[k : k + 2], 16) for k in (1, 3, 5)]) / 255
        hits = (np.abs(canvas - rgb) < 0.08).all(axis=2).sum()
        assert hits > least, f"{colour}: {hits} pixels in the canvas"
        outside = (np.abs(image[650:] - rgb) < 0.04).all(axis=2).sum()
        assert outside < hits  # drawn in the canvas, not elsewhere on the page


def test_the_report_shows_a_view_per_motion_only_when_given(motion: Motion, tmp_path: Path) -> None:
    run = tmp_path / "run"
    invoke("simulate", "--duration", "0.5", "--out", str(run), "-q")
    plain = build_report(run)
    assert "<script" not in plain
    assert "view3d-section" not in plain
    text = build_report(run, spatial=[motion, motion])
    found = parse(text)
    assert not found.errors
    assert {"view3d-section", "view3d-1", "view3d-2"} <= set(found.ids)
    assert 'href="#view3d-section"' in text  # in the table of contents
    assert [a.get("type") for t, a in tags(text).tags if t == "script"] == ["application/json", None] * 2
    assert "http:" not in text
    assert "https:" not in text


def test_model_view_writes_the_page(tmp_path: Path) -> None:
    app = typer.Typer()
    register(app)
    out = tmp_path / "v.html"
    result = CliRunner().invoke(app, ["model", "view", PRESET, "--seconds", "0.2", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{out}\n"
    assert len(embedded(out.read_text(encoding="utf-8"))["t"]) == 5  # type: ignore[arg-type]
    bad = CliRunner().invoke(app, ["model", "view", PRESET, "--out", str(tmp_path / "v.png")])
    assert bad.exit_code == 1
    assert (
        bad.stderr.strip() == f"error: --out {tmp_path / 'v.png'}: the view is a web page; give a .html file"
    )
