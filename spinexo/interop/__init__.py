"""Toolchain interoperability: controllers exported as FMUs, the interfaces of the hardware slots
(plant, torso, sensors) a user's FMU must offer, checks of FMU files before a run, and the
cross-tool matrix (our master, FMPy, libcosim). See docs/interop.md.
"""
