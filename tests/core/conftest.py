"""Fixtures of the core tests; their helpers are in core_helpers.py."""
import pytest

from core_helpers import ROOT


@pytest.fixture
def root():
    return ROOT
