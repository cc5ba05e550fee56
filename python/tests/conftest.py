"""Shared paths of the Python package's tests."""

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIXTURES = pathlib.Path(__file__).resolve().parent / "fixtures"


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT
