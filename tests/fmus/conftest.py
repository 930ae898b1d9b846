"""Fixtures of the FMU tests: every FMU is built once per session (cached across sessions)."""

import pytest

from spinexo.fmus import available, fmu_path


@pytest.fixture(scope="session")
def fmus() -> dict:
    """name -> path of the built .fmu, for every FMU of fmus/."""
    return {name: fmu_path(name) for name in available()}
