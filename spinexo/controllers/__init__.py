"""Controllers composed from ``spinexo.blocks`` with ``control.interconnect``.

``make_controller(name, **params)`` builds a named controller (``CONTROLLERS``); ``compose``
builds one from any blocks; ``fast.compile(system)`` returns an evaluator with the same
``dynamics`` / ``output`` API that evaluates the interconnection in an order computed once.
"""

from spinexo.controllers.compose import DIAGNOSTICS, HARDWARE_INPUTS, OUTPUTS, compose
from spinexo.controllers.registry import CONTROLLERS, make_controller

__all__ = ["CONTROLLERS", "DIAGNOSTICS", "HARDWARE_INPUTS", "OUTPUTS", "compose",
           "make_controller"]
