"""The collision scenario exported by ``spinexo export-ssp`` (plant, torso and the controller as
an FMU in one SSP file) runs in libcosim like in our master (Jacobi)."""

import numpy as np

from spinexo.cli import main
from spinexo.experiments import collision
from spinexo.experiments.runs import diagram_path
from spinexo.interop import matrix

STEPS = 300


def test_exported_collision_runs_in_libcosim_as_in_our_master(tmp_path):
    ssp = tmp_path / "collision.ssp"
    settings = [f"--set={text}" for text in collision.SHORT[1:]] + ["--set=experiment.algorithm=jacobi", "--set=experiment.output_interval=0.001"]
    assert main(["export-ssp", str(diagram_path(collision.DIAGRAM)), str(ssp), *settings]) == 0
    ours = matrix.run_spinexo_ssp(ssp, STEPS)
    theirs = matrix.run_libcosim_ssp(ssp, STEPS)
    assert np.ptp(ours["plant.x[1]"]) > 1e-4          # the platform moves along the line
    assert {"controller.duty[1]", "torso.f_ext[1]", "plant.q[1]"} <= set(ours)
    cell = matrix.compare(ours, theirs)
    assert cell.status in ("equal", "close") and cell.error < 1e-9
