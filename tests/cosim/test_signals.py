import pytest

from spinexo.cosim.signals import compact, parse_reference
from spinexo.errors import SpinexoError


def test_range_expands_inclusive_one_based():
    ref = parse_reference("plant.q[2:4]", "here")
    assert ref.scalars(["q[1]", "q[2]", "q[3]", "q[4]"]) == ["q[2]", "q[3]", "q[4]"]


def test_bare_name_takes_every_indexed_port_in_index_order():
    ref = parse_reference("plant.q", "here")
    assert ref.scalars(["q[10]", "q[2]", "q[1]", "v[1]"]) == ["q[1]", "q[2]", "q[10]"]


def test_missing_port_names_closest():
    ref = parse_reference("plant.duty[1:7]", "here")
    with pytest.raises(SpinexoError, match=r"duty\[7\] \(closest: duty\[6\]"):
        ref.scalars([f"duty[{i}]" for i in range(1, 7)])


@pytest.mark.parametrize("text", ["plant", "plant.q[0:2]", "plant.q[3:2]", "plant.q[1..6]", "1x.q"])
def test_bad_references_are_rejected_with_the_location(text):
    with pytest.raises(SpinexoError, match="^here: "):
        parse_reference(text, "here")


def test_compact_folds_runs_back():
    names = ["q[1]", "q[2]", "q[3]", "x", "q[5]", "f[1]", "f[2]"]
    assert compact(names) == ["q[1:3]", "x", "q[5]", "f[1:2]"]
