"""Compose blocks into a controller with ``control.interconnect`` (signals joined by name).

The hardware boundary is fixed: inputs ``q_meas[1..6]``, ``f_meas[1..6]``; outputs
``duty[1..6]`` and the diagnostics the master records (``DIAGNOSTICS``). Any set of blocks whose
signal names line up composes, e.g. a new controller in a few lines::

    model = ModelTerms(SGP.default())
    blocks = [trajectory(model, delta_x_mm_deg=[0, 10, 0, 0, 0, 0], t_f=5.0),
              pose_estimator(model), wrench_estimator(model), idc(model, K_p=400, K_d=40),
              wrench_to_duty(model), supervisor(model)]
    controller = compose(blocks, name="my_idc")
"""

from __future__ import annotations

import control
import numpy as np

from spinexo.blocks.core import names
from spinexo.errors import SpinexoError

HARDWARE_INPUTS = names("q_meas", 6) + names("f_meas", 6)
DIAGNOSTICS = names("X_hat", 6) + names("X_hat_dot", 6) + names("X_d", 6) + names("F", 6) + \
    names("F_m", 6) + names("tau", 6) + names("theta_hat", 7) + \
    ["fk_ok", "supervisor_tripped", "supervisor_reason"]
OUTPUTS = names("duty", 6) + DIAGNOSTICS


def compose(blocks, name: str, outputs: list[str] | None = None) -> control.InterconnectedSystem:
    """The interconnection of ``blocks``: every input of a block must be fed by another block's
    output of the same name or by a hardware input; ``outputs`` default to ``OUTPUTS``."""
    outputs = OUTPUTS if outputs is None else outputs
    produced = {label: block.name for block in blocks for label in block.output_labels}
    for block in blocks:
        for label in block.input_labels:
            if label not in produced and label not in HARDWARE_INPUTS:
                raise SpinexoError(f"input {label} of block {block.name} is fed by no block",
                                   f"controller {name}")
    missing = [label for label in outputs if label not in produced]
    if missing:
        raise SpinexoError(f"no block produces the output(s) {', '.join(missing)}",
                           f"controller {name}")
    dts = {block.dt for block in blocks}
    if len(dts) != 1:
        raise SpinexoError(f"blocks run at different periods {sorted(dts)}", f"controller {name}")
    system = control.interconnect(list(blocks), inputs=HARDWARE_INPUTS, outputs=outputs,
                                  dt=dts.pop(), name=name, check_unused=False)
    unfed = np.flatnonzero(~(system.connect_map.any(axis=1) | system.input_map.any(axis=1)))
    if unfed.size:  # interconnect's own wiring must agree with the check above
        raise SpinexoError(f"{unfed.size} block inputs left unconnected", f"controller {name}")
    return system
