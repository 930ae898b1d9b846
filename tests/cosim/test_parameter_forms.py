"""Array FMU parameters given as lists, and --set reaching into a controller block's table."""

import numpy as np
import pytest

from spinexo.cosim.diagram import diagram_from_dict
from spinexo.cosim.run import run_diagram
from spinexo.errors import SpinexoError


def _plant_diagram(max_force):
    return {
        "experiment": {"stop": 0.01, "step": 0.001},
        "components": {"plant": {"kind": "fmu", "fmu": "builtin:sgp_plant",
                                 "parameters": {"max_force": max_force},
                                 "inputs": {f"duty[{i}]": 1.0 for i in range(1, 7)}}},
        "record": {"signals": ["plant.f_act[1:6]"]},
    }


def test_list_sets_each_element_of_an_array_parameter():
    forces = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
    result = run_diagram(diagram_from_dict(_plant_diagram(forces)))
    first = np.array([result.signals[f"plant.f_act[{i}]"][0] for i in range(1, 7)])
    assert np.allclose(first, forces)  # full duty at rest gives exactly max_force


def test_list_of_the_wrong_length_names_the_parameter():
    with pytest.raises(SpinexoError, match=r"parameters.max_force: .*6 elements max_force\[...\]"):
        run_diagram(diagram_from_dict(_plant_diagram([1.0, 2.0])))


def test_set_reaches_into_a_table_parameter():
    raw = {"experiment": {"stop": 0.01, "step": 0.001},
           "components": {"c": {"kind": "controller", "controller": "aidc",
                                "parameters": {"law": {"K_p": 1.0, "regressor": "measured"}}}}}
    diagram = diagram_from_dict(raw, overrides=["c.law.regressor=desired"])
    assert diagram.components["c"].parameters["law"] == {"K_p": 1.0, "regressor": "desired"}
