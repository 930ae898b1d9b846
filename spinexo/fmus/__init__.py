"""The simulated hardware as FMI co-simulation FMUs built from the C sources in ``fmus/``.

``fmu_path(name)`` returns the built ``.fmu`` (building it on first use, and again whenever its
sources change); ``build_all()`` builds every FMU. See docs/fmus.md.
"""

from spinexo.fmus.build import available, build_all, fmu_path

__all__ = ["available", "build_all", "fmu_path"]
