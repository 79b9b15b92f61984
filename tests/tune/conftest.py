"""The tuning tests: the paper's γ = 1.4 warns (documented); tiny studies on short runs."""

from __future__ import annotations

import warnings
from collections.abc import Iterator

import pytest

from uvms.controllers import GainWarning


@pytest.fixture(autouse=True)
def _paper_gamma() -> Iterator[None]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        yield
