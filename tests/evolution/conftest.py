"""Shared fixtures of the evolution tests."""

from __future__ import annotations

import pytest

from ga_nas.encoding import GenomeLayout

INPUTS = ("Fy", "Mz", "Fz")
OUTPUTS = ("alpha", "mu")


@pytest.fixture
def layout() -> GenomeLayout:
    """The layout of the first thesis run (Sec. 5.4.5): 3 inputs, up to 16 and 8 nodes, 18 bits."""
    return GenomeLayout(INPUTS, OUTPUTS, hidden=[(0, 16), (0, 8)])
