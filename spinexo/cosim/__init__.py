"""The co-simulation master: participants, diagrams, stepping algorithms, recording.

``Participant`` is the step contract (``spinexo.cosim.participant``); ``StepError`` is what a
participant raises when a step fails. ``load_diagram`` + ``run_diagram`` run a diagram file
(docs/cosim.md, diagrams/README.md).
"""

from spinexo.cosim.participant import Participant, StepError
from spinexo.cosim.diagram import load_diagram
from spinexo.cosim.run import RunOptions, RunResult, run_diagram

__all__ = ["Participant", "StepError", "load_diagram", "RunOptions", "RunResult", "run_diagram"]
