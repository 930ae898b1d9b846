"""The build machinery: caching by content hash, generated header == modelDescription, errors."""

import re
import zipfile

import pytest
from fmpy import read_model_description

from spinexo.errors import SpinexoError
from spinexo.fmus import build
from spinexo.fmus.defaults import resolve_default
from spinexo.fmus.spec import load_spec


def test_current_fmu_is_not_rebuilt(fmus):
    before = fmus["test_gain"].stat().st_mtime_ns
    assert build.fmu_path("test_gain") == fmus["test_gain"]
    assert fmus["test_gain"].stat().st_mtime_ns == before


def test_hash_follows_every_source_byte():
    files = build.fmu_files(build.load("test_oscillator"))
    digest = build.content_hash(files)
    for path in files:
        changed = dict(files)
        changed[path] = files[path] + b" "
        assert build.content_hash(changed) != digest, path


def test_stale_stamp_triggers_a_rebuild(fmus, tmp_path, monkeypatch):
    built = []
    monkeypatch.setattr(build, "build_dir", lambda: tmp_path)
    monkeypatch.setattr(build, "_build", lambda spec, files, target: (built.append(spec.name),
                                                                      target.write_bytes(b"x")))
    build.fmu_path("test_gain")
    build.fmu_path("test_gain")
    assert built == ["test_gain"]
    (tmp_path / "test_gain.fmu.sha256").write_text("old\n")
    build.fmu_path("test_gain")
    assert built == ["test_gain", "test_gain"]


@pytest.mark.parametrize("name", ["test_gain", "test_oscillator"])
def test_header_matches_model_description(fmus, name):
    description = read_model_description(str(fmus[name]))
    with zipfile.ZipFile(fmus[name]) as archive:
        header = archive.read("sources/model_variables.h").decode()
        assert any(n.startswith("binaries/") for n in archive.namelist())
        for source in description.buildConfigurations[0].sourceFileSets[0].sourceFiles:
            assert f"sources/{source}" in archive.namelist()
    assert f'#define MODEL_GUID "{description.guid}"' in header
    for variable in description.modelVariables:
        if "[" not in variable.name:
            assert re.search(rf"#define VR_{variable.name} {variable.valueReference}\b", header)


def test_unknown_fmu_names_the_available_ones():
    with pytest.raises(SpinexoError, match="no FMU named 'nope'.*test_gain"):
        build.fmu_path("nope")


def test_spec_error_names_the_field(tmp_path):
    folder = tmp_path / "broken"
    folder.mkdir()
    (folder / "model.c").write_text("")
    (folder / "fmu.toml").write_text(
        'description = "x"\nsources = ["model.c"]\n'
        '[[variables]]\nname = "k"\ncausality = "parameter"\nstart = 1.0\ndescription = "gain"\n')
    with pytest.raises(SpinexoError, match=r"fmus/broken/fmu.toml: variables\[0\].unit"):
        load_spec(folder, resolve_default)


def test_cli_builds_and_reports_unknown_names(fmus, capsys):
    from spinexo.cli import main

    assert main(["fmus", "build", "test_gain"]) == 0
    assert capsys.readouterr().out.strip() == str(fmus["test_gain"])
    assert main(["fmus", "build", "nope"]) == 2
    assert "no FMU named 'nope'" in capsys.readouterr().err
