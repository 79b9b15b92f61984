"""The scenario template reads as TOML comments: no Sphinx markup, only files that ship with uvms."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import pytest

from uvms.config import planar_template, spatial_template, template
from uvms.controllers import GainWarning

ROOT = Path(__file__).resolve().parents[2]


TEMPLATES = {"paper": template, "planar": planar_template, "spatial": spatial_template}


def _text(kind: str) -> str:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return TEMPLATES[kind]()


@pytest.mark.parametrize("kind", TEMPLATES)
def test_the_template_carries_no_sphinx_markup(kind: str) -> None:
    text = _text(kind)
    for pattern in (r":(data|class|func|meth|attr|mod):`", r"``", r"\bFalse\b", r"\bTrue\b", r"\bNone\b"):
        assert not re.search(pattern, text), pattern


@pytest.mark.parametrize("kind", TEMPLATES)
def test_every_file_the_template_cites_is_in_the_repository(kind: str) -> None:
    cited = set(re.findall(r"[\w./-]+\.md\b", _text(kind)))
    assert cited  # it does point the reader somewhere
    missing = sorted(name for name in cited if not (ROOT / name).exists())
    assert not missing, missing
