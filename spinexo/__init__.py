"""spinexo: co-simulation, control and hardware testing of a robotic spine exoskeleton.

The robot is the Stewart-Gough platform (SGP) of Farhadiyadkuri et al., "Control Strategy for a
Developed Robotic Spine Exoskeleton" (the seed paper). Layers, each importing only those below:
``model`` (numpy/numba SGP model), ``fmus`` (FMU build), ``blocks``/``controllers``
(python-control), ``cosim`` (the master), ``hil`` (the cRIO link), ``experiments`` and ``cli``.
"""

__version__ = "0.1.0"
