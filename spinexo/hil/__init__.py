"""Hardware in the loop: the cRIO UDP protocol, the link participant, the cRIO emulator.

``make_link(url, inputs, outputs, control_step, **options)`` is the participant that takes the
place of the simulated hardware group when a run is given ``--hardware udp://HOST:PORT``.
The protocol is specified in docs/crio-protocol.md (``spinexo.hil.protocol`` implements it);
``spinexo crio-emulator [--diagram D.toml]`` serves simulated hardware behind it (a diagram's
hardware group, ``spinexo.hil.hardware``) and ``spinexo crio-check`` tests whatever answers at an
address (the emulator or a lab's cRIO).
"""

from spinexo.hil.link import HilLink, LinkOptions, make_link
from spinexo.hil.protocol import ProtocolError

__all__ = ["HilLink", "LinkOptions", "ProtocolError", "make_link"]
