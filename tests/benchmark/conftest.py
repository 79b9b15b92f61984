"""What every benchmark test shares: the default gains' warnings kept out of the way."""

from __future__ import annotations

import warnings
from collections.abc import Iterator

import pytest

from uvms.controllers import GainWarning


@pytest.fixture(autouse=True)
def _paper_gamma() -> Iterator[None]:
    """The paper's NFTSMC default (γ = 1.4 <= p/q) warns at every run: not news to these tests."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        yield
