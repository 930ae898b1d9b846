"""The co-simulation master: participants, diagrams, stepping algorithms, recording.

``Participant`` is the step contract (``spinexo.cosim.participant``); ``StepError`` is what a
participant raises when a step fails.
"""

from spinexo.cosim.participant import Participant, StepError

__all__ = ["Participant", "StepError"]
