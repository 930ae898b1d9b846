"""Fixtures of the interop tests: the exported controller, the two-layer torso, FMU rewriting."""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

import pytest

from spinexo.interop import matrix


@pytest.fixture(scope="session")
def interop_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("interop")


@pytest.fixture(scope="session")
def controller_fmu(interop_dir) -> Path:
    """The closed loop's controller (matrix.LOOP_CONTROLLER) exported as an FMU."""
    from spinexo.interop.export_fmu import export_controller_fmu

    name, parameters = matrix.LOOP_CONTROLLER
    return export_controller_fmu(name, parameters, interop_dir / "controller.fmu")


@pytest.fixture(scope="session")
def two_layer_fmu(interop_dir) -> Path:
    return matrix.build_two_layer_torso(interop_dir)


def rewrite_fmu(source: Path, target: Path, xml=None, drop: tuple[str, ...] = ()) -> Path:
    """Copy an FMU, changing modelDescription.xml with ``xml(text) -> text`` and leaving out the
    members whose names start with one of ``drop``."""
    with zipfile.ZipFile(source) as original, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as copy:
        for item in original.infolist():
            if item.filename.startswith(drop):
                continue
            content = original.read(item.filename)
            if item.filename == "modelDescription.xml" and xml is not None:
                content = xml(content.decode("utf-8")).encode("utf-8")
            copy.writestr(item, content)
    return target


def sub_once(pattern: str, replacement: str):
    """An ``xml`` function for rewrite_fmu that must change exactly one match."""

    def change(text: str) -> str:
        new, count = re.subn(pattern, replacement, text, count=1)
        assert count == 1, f"{pattern!r} not found"
        return new

    return change
