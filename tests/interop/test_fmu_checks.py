"""Bad FMU files fail before any run with one message naming the file and the problem."""

import zipfile

import pytest

from spinexo.errors import SpinexoError
from spinexo.fmus import available, fmu_path
from spinexo.cosim.fmu_checks import check_fmu_file
from tests.interop.conftest import rewrite_fmu, sub_once


@pytest.fixture(scope="module")
def gain():
    return fmu_path("test_gain")


def failure(path) -> str:
    with pytest.raises(SpinexoError) as caught:
        check_fmu_file(path)
    assert caught.value.where == str(path)  # the message names the file
    return caught.value.problem


def test_good_fmus_pass(controller_fmu, two_layer_fmu):
    for path in [fmu_path(name) for name in available()] + [controller_fmu, two_layer_fmu]:
        facts = check_fmu_file(path)
        assert facts.binary == f"binaries/linux64/{facts.model_identifier}.so"
        assert facts.major == 2


def test_a_truncated_archive_is_not_a_zip(gain, tmp_path):
    bad = tmp_path / "truncated.fmu"
    bad.write_bytes(gain.read_bytes()[: gain.stat().st_size // 2])
    assert "not a readable zip archive" in failure(bad)


def test_a_flipped_byte_fails_the_crc_check(gain, tmp_path):
    with zipfile.ZipFile(gain) as archive:
        info = archive.getinfo("modelDescription.xml")
    data = bytearray(gain.read_bytes())
    # the member's data starts after its local header (30 bytes + name + extra field)
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    data[start + info.compress_size // 2] ^= 0xFF
    bad = tmp_path / "flipped.fmu"
    bad.write_bytes(bytes(data))
    problem = failure(bad)
    assert problem.startswith("corrupt zip archive") and "modelDescription.xml" in problem


def test_a_model_description_failing_the_schema(gain, tmp_path):
    bad = rewrite_fmu(gain, tmp_path / "schema.fmu", xml=sub_once('causality="input"', 'causality="sideways"'))
    problem = failure(bad)
    assert problem.startswith("modelDescription.xml fails the FMI 2.0 schema: line ")
    assert "causality" in problem and "sideways" in problem


def test_malformed_xml(gain, tmp_path):
    bad = rewrite_fmu(gain, tmp_path / "malformed.fmu", xml=lambda text: text.replace("</fmiModelDescription>", ""))
    assert failure(bad).startswith("modelDescription.xml is not well-formed XML")


def test_no_binary_for_this_platform(gain, tmp_path):
    bad = rewrite_fmu(gain, tmp_path / "nobinary.fmu", drop=("binaries/linux64",))
    problem = failure(bad)
    assert problem.startswith("no binary for this platform: binaries/linux64/test_gain.so is not in the archive")
    assert "sources/" in problem  # the FMU could be compiled here, and the message says how


@pytest.mark.parametrize("version", ["1.0", "4.0"])
def test_an_unsupported_fmi_version(gain, tmp_path, version):
    bad = rewrite_fmu(gain, tmp_path / "version.fmu", xml=sub_once('fmiVersion="2.0"', f'fmiVersion="{version}"'))
    assert failure(bad) == (f"FMI version {version} is not supported (spinexo runs FMI 2.0 and 3.0 "
                            "co-simulation FMUs)")


def test_a_guid_mismatch(gain, tmp_path):
    real = check_fmu_file(gain).guid
    other = "{01234567-89ab-cdef-0123-456789abcdef}"
    bad = rewrite_fmu(gain, tmp_path / "guid.fmu", xml=sub_once(f'guid="{real}"', f'guid="{other}"'))
    assert failure(bad) == (f"GUID mismatch: modelDescription.xml says {other} but the binary "
                            f"binaries/linux64/test_gain.so was built for {real}")
    # the FMU itself refuses to instantiate: the check says before the run what would fail in it
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    unzipped = extract(str(bad))
    slave = FMU2Slave(guid=other, unzipDirectory=unzipped, modelIdentifier="test_gain", instanceName="g")
    with pytest.raises(Exception, match="instantiate"):
        slave.instantiate()


def test_model_exchange_only(gain, tmp_path):
    to_model_exchange = sub_once(r"(?s)<CoSimulation .*?</CoSimulation>", '<ModelExchange modelIdentifier="test_gain"/>')
    bad = rewrite_fmu(gain, tmp_path / "me.fmu", xml=to_model_exchange)
    assert "no co-simulation interface" in failure(bad)


def test_the_locator_can_name_the_diagram_field(tmp_path):
    with pytest.raises(SpinexoError) as caught:
        check_fmu_file(tmp_path / "absent.fmu", "collision.toml: components.torso.fmu")
    assert str(caught.value) == f"collision.toml: components.torso.fmu: {tmp_path / 'absent.fmu'}: no such FMU file"


def test_missing_file_and_missing_description(gain, tmp_path):
    assert failure(tmp_path / "absent.fmu") == "no such FMU file"
    bad = rewrite_fmu(gain, tmp_path / "nodescription.fmu", drop=("modelDescription.xml",))
    assert failure(bad) == "no modelDescription.xml at the root of the archive"
