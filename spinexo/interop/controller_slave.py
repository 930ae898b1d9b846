"""The pythonfmu slave of an exported controller: the script ``spinexo export-fmu`` puts in the
FMU (renamed after its content hash, see ``export_fmu``). It adapts
``spinexo.interop.controller_runtime.ControllerRuntime`` to pythonfmu's variables; the FMU needs
spinexo (and its dependencies) importable in the Python that runs it.

pythonfmu finds the class by the pattern ``class NAME(Fmi2Slave):``, so it derives directly
from ``Fmi2Slave``.
"""

from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status


class SpinexoController(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from spinexo.interop.controller_runtime import ControllerRuntime

        self.runtime = runtime = ControllerRuntime.from_resources(self.resources)
        self.modelName = runtime.model_name
        self.description = f"spinexo controller {runtime.name!r} (python-control), dt = {runtime.dt:g} s"
        self.author = "spinexo export-fmu"
        self.default_experiment = DefaultExperiment(start_time=0.0, step_size=runtime.dt)
        for i, name in enumerate(runtime.inputs):
            self.register_variable(Real(
                name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                getter=lambda i=i: float(runtime.u[i]), setter=lambda value, i=i: runtime.set_input(i, value)))
        for i, name in enumerate(runtime.outputs):
            self.register_variable(Real(
                name, causality=Fmi2Causality.output, variability=Fmi2Variability.discrete,
                getter=lambda i=i: runtime.output(i)))

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.runtime.reset(start_time)

    def do_step(self, current_time, step_size):
        """Advance; a step that is no whole number of periods is refused (fmi2Discard) with a
        logged message (pythonfmu passes messages on only with debug logging switched on). An
        exception would make pythonfmu answer fmi2Fatal."""
        from spinexo.errors import SpinexoError

        try:
            self.runtime.advance(step_size)
        except SpinexoError as error:
            self.log(str(error), Fmi2Status.error)
            return False
        return True

    def to_xml(self, model_options=dict()):  # noqa: B006 - pythonfmu's signature
        from spinexo.interop.controller_runtime import signal_unit
        from spinexo.interop.pythonfmu_xml import finish

        names = self.runtime.inputs + self.runtime.outputs
        units = {name: signal_unit(name) for name in names if signal_unit(name)}
        return finish(super().to_xml(model_options), units)
