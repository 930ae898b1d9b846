"""The cross-tool matrix: every FMU row run by every master column, and the results compared.

Rows are FMUs -- spinexo's own (C sources, FMI 2.0), the exported controller
(``spinexo export-fmu``, pythonfmu), the two-layer torso example (a user's pythonfmu FMU), the
FMU of FMPy's template (FMI 3.0, C, built with CMake) -- and the closed loop of plant, torso,
sensors and exported controller as an SSP file (``spinexo export-ssp``). Columns are our master,
FMPy (``fmpy.simulate_fmu`` for one FMU, ``fmpy.ssp`` for the SSP) and libcosim (libcosimpy).

A single FMU runs ``STANDALONE_STEPS`` steps of ``STEP`` with its inputs held at their start
values; the reference is our master (for the exported controller: the python-control controller
it was made from, run by our master). The closed loop runs ``LOOP_STEPS`` steps, Jacobi; its
reference is our master with the python-control controller in place of its FMU. Each cell
compares the values after every step, t_1 ... t_N, of every output: ``bit for bit``, or the
largest difference relative to 1 + |reference| when it is at most ``TOLERANCE``, or the reason
the results differ by construction (then the cell checks that reason: the run is compared
with our master made to do the same thing). ``render_table`` turns the rows into the Markdown
table of docs/interop.md; ``spinexo interop-matrix`` writes it there.
"""

from __future__ import annotations

import datetime
import platform
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spinexo.errors import SpinexoError

STEP = 1e-3
STANDALONE_STEPS = 100
LOOP_STEPS = 200
TOLERANCE = 1e-9
COLUMNS = {"spinexo": "spinexo master", "fmpy": "FMPy", "libcosim": "libcosim"}
BEGIN, END = "<!-- interop-matrix:begin -->", "<!-- interop-matrix:end -->"

# The closed loop: as diagrams/collision.toml (ideal 1000 N actuators, the impedance law), a
# move of (-2, -4) mm in x, y over 0.4 s, sensors without noise
LOOP_CONTROLLER = ("impedance", {"trajectory": {"delta_x_mm_deg": [-2.0, -4.0, 0.0, 0.0, 0.0, 0.0],
                                                "t_start": 0.0, "t_f": 0.4},
                                 "wrench_to_duty": {"max_force": [1000.0] * 6}})
LOOP_PLANT = {"actuator_model": 0} | {f"max_force[{i}]": 1000.0 for i in range(1, 7)}
LOOP_SENSORS = {"noise": False}


@dataclass
class Cell:
    status: str  # "equal" | "close" | "differs" | "n/a" | "error" | "reference"
    detail: str
    error: float | None = None

    @property
    def ok(self) -> bool:
        return self.status in ("equal", "close", "n/a", "reference")


@dataclass
class Row:
    label: str
    made_by: str
    fmi: str
    cells: dict[str, Cell] = field(default_factory=dict)


Signals = dict[str, np.ndarray]  # "component.variable" -> values at t_1 ... t_N


def compare(reference: Signals, other: Signals) -> Cell:
    """How ``other`` matches ``reference`` (every signal of the reference, same length)."""
    missing = [name for name in reference if name not in other]
    if missing:
        return Cell("error", f"missing signals {', '.join(missing[:3])}")
    worst, where, identical = 0.0, "", True
    for name, ref in reference.items():
        theirs = other[name]
        if theirs.shape != ref.shape:
            return Cell("error", f"{name}: {theirs.shape[0]} points instead of {ref.shape[0]}")
        if np.array_equal(ref, theirs):
            continue
        identical = False
        relative = np.abs(theirs - ref) / (1.0 + np.abs(ref))
        relative = np.where(np.isnan(relative), np.inf, relative)
        k = int(np.argmax(relative))
        if relative[k] > worst:
            worst, where = float(relative[k]), f"{name} at t_{k + 1}"
    if identical:
        return Cell("equal", "bit for bit", 0.0)
    if worst <= TOLERANCE:
        return Cell("close", f"max rel. diff {worst:.1e}", worst)
    return Cell("differs", f"rel. diff {worst:.1e} ({where})", worst)


# --- the masters -----------------------------------------------------------------------------

def run_spinexo(raw: dict, steps: int) -> Signals:
    """Our master on a diagram dict: every output, t_1 ... t_N."""
    from spinexo.cosim.diagram import diagram_from_dict

    return _spinexo_signals(diagram_from_dict(raw), steps)


def run_spinexo_ssp(path: Path, steps: int) -> Signals:
    from spinexo.cosim.diagram import load_diagram

    return _spinexo_signals(load_diagram(path), steps)


def _spinexo_signals(diagram, steps: int) -> Signals:
    from spinexo.cosim.run import RunOptions, run_diagram

    result = run_diagram(diagram, RunOptions())
    if result.status != "completed":
        raise SpinexoError(f"our master stopped: {result.reason}", diagram.name)
    signals = result.signals
    return {name: np.array(signals[name][1:steps + 1]) for name in signals.dtype.names if name != "time"}


def run_fmpy_fmu(path: Path, inputs: dict, outputs: list[str], steps: int) -> Signals:
    from fmpy import simulate_fmu

    result = simulate_fmu(str(path), stop_time=steps * STEP, step_size=STEP, output_interval=STEP,
                          start_values=dict(inputs), output=list(outputs), fmi_type="CoSimulation")
    return {f"c.{name}": np.array(result[name][1:steps + 1]) for name in outputs}


def run_libcosim_fmu(path: Path, inputs: dict, outputs: list[str], steps: int) -> Signals:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    execution = CosimExecution.from_step_size(step_size=int(round(STEP * 1e9)))
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(path), instance_name="c"))
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    for name, value in inputs.items():
        execution.real_initial_value(index, refs[name], float(value))
    rows = _libcosim_steps(execution, {index: [refs[name] for name in outputs]}, steps)
    return {f"c.{name}": rows[:, k] for k, name in enumerate(outputs)}


def run_libcosim_ssp(path: Path, steps: int) -> Signals:
    from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution

    execution = CosimExecution.from_ssp_file(str(path))
    names, wanted = [], {}
    for info in execution.slave_infos():
        slave = info.name.decode()
        for variable in execution.slave_variables(info.index):
            if (variable.causality == CosimVariableCausality.OUTPUT.value
                    and variable.type == CosimVariableType.REAL.value):
                names.append(f"{slave}.{variable.name.decode()}")
                wanted.setdefault(info.index, []).append(variable.reference)
    rows = _libcosim_steps(execution, wanted, steps)
    return {name: rows[:, k] for k, name in enumerate(names)}


def _libcosim_steps(execution, wanted: dict[int, list[int]], steps: int) -> np.ndarray:
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    rows = []
    for _ in range(steps):
        if not execution.step(1):
            raise SpinexoError("libcosim failed a step (see its log)", "libcosim")
        row = []
        for index, refs in wanted.items():
            row += observer.last_real_values(index, refs)
        rows.append(row)
    return np.array(rows)


def run_fmpy_ssp(path: Path, raw: dict, steps: int) -> Signals:
    """fmpy.ssp on our SSP; it ignores the file's parameter bindings, so they are handed over."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet

    # Python values, not strings: fmpy.ssp tests a Boolean as ``value != 0.0``
    parameters = ParameterSet(parameters=[
        Parameter(name=f"{name}.{key}", type="Real", value=value)
        for name, spec in raw["components"].items() for key, value in spec.get("parameters", {}).items()])
    result = simulate_ssp(str(path), stop_time=steps * STEP, step_size=STEP, parameter_set=parameters)
    return {name: np.array(result[name][:steps]) for name in result.dtype.names if name != "time"}


# --- the rows --------------------------------------------------------------------------------

def start_inputs(path: Path) -> dict[str, float]:
    """Every input of the FMU at its start value (as modelDescription.xml writes it)."""
    from spinexo.cosim.fmu import FmuDescription

    description = FmuDescription(Path(path), str(path))
    return {name: float(description.variables[name].start or 0.0) for name in description.inputs}


def standalone_row(spec: "FmuRow") -> Row:
    """One FMU in every column with its inputs at their start values, against ``spec.reference``
    (default: our master on the same FMU)."""
    from spinexo.cosim.fmu import FmuDescription

    path = spec.path
    description = FmuDescription(Path(path), str(path))
    inputs, outputs = start_inputs(path), list(description.outputs)
    row = Row(spec.label, spec.made_by, description.model.fmiVersion)
    steps = STANDALONE_STEPS
    ours = _attempt(lambda: run_spinexo(single_fmu(path, inputs, steps), steps))
    if spec.reference is None:
        row.cells["spinexo"] = ours if isinstance(ours, Cell) else Cell("reference", "reference")
        reference = ours
    else:
        reference = _attempt(lambda: spec.reference(inputs))
        if not isinstance(reference, Cell):
            row.cells["spinexo"] = ours if isinstance(ours, Cell) else compare(reference, ours)
    if isinstance(reference, Cell):
        row.cells.update({c: Cell("error", f"no reference: {reference.detail}") for c in COLUMNS
                          if c not in row.cells})
        return row
    row.cells["fmpy"] = _cell(reference, lambda: run_fmpy_fmu(path, inputs, outputs, steps))
    if description.version == 2:
        row.cells["libcosim"] = _cell(reference, lambda: run_libcosim_fmu(path, inputs, outputs, steps))
    else:
        row.cells["libcosim"] = Cell("n/a", "libcosim runs FMI 1.0 / 2.0 only")
    return row


def single_fmu(path: Path, inputs: dict, steps: int) -> dict:
    """The diagram dict of one FMU (component ``c``) with constant inputs, Jacobi."""
    return {"experiment": {"stop": steps * STEP, "step": STEP, "algorithm": "jacobi"},
            "components": {"c": {"kind": "fmu", "fmu": str(path), "inputs": dict(inputs)}}}


def controller_reference(controller: str, parameters: dict, inputs: dict, steps: int) -> Signals:
    """The python-control controller in our master with constant inputs (the exported FMU's reference)."""
    raw = {"experiment": {"stop": steps * STEP, "step": STEP, "algorithm": "jacobi"},
           "components": {"c": {"kind": "controller", "controller": controller, "parameters": parameters,
                                "inputs": inputs}}}
    return run_spinexo(raw, steps)


def closed_loop(controller_fmu: Path | None, steps: int = LOOP_STEPS, torso: str = "builtin:torso",
                sensors: bool = True) -> dict:
    """The diagram dict of plant + torso + sensors + controller (the FMU, or with ``None`` the
    python-control controller it was exported from), Jacobi; ``sensors=False`` connects the
    controller to the plant's leg lengths and the torso's pad forces directly (ideal sensors)."""
    name, parameters = LOOP_CONTROLLER
    controller = ({"kind": "fmu", "fmu": str(controller_fmu)} if controller_fmu is not None else
                  {"kind": "controller", "controller": name, "parameters": parameters})
    components = {
        "plant": {"kind": "fmu", "fmu": "builtin:sgp_plant", "parameters": dict(LOOP_PLANT)},
        "torso": {"kind": "fmu", "fmu": torso},
        "sensors": {"kind": "fmu", "fmu": "builtin:sensors", "parameters": dict(LOOP_SENSORS)},
        "controller": controller,
    }
    connections = {
        "torso.x[1:6]": "plant.x[1:6]", "torso.v[1:6]": "plant.v[1:6]",
        "plant.f_ext[1:6]": "torso.f_ext[1:6]",
        "sensors.q[1:6]": "plant.q[1:6]", "sensors.f_pad[1:6]": "torso.f_pad[1:6]",
        "controller.q_meas[1:6]": "sensors.q_meas[1:6]", "controller.f_meas[1:6]": "sensors.f_meas[1:6]",
        "plant.duty[1:6]": "controller.duty[1:6]",
    }
    if not sensors:
        del components["sensors"], connections["sensors.q[1:6]"], connections["sensors.f_pad[1:6]"]
        connections["controller.q_meas[1:6]"] = "plant.q[1:6]"
        connections["controller.f_meas[1:6]"] = "torso.f_pad[1:6]"
    return {"name": "closed_loop", "experiment": {"stop": steps * STEP, "step": STEP, "algorithm": "jacobi"},
            "components": components, "connections": connections}


def zero_first_step(raw: dict) -> dict:
    """``raw`` with every connected input held at 0 over the first step (what fmpy.ssp does:
    it starts every connector at 0.0 instead of propagating the initial outputs)."""
    events = [{"time": 0.0, "until": STEP, "override": destination, "value": 0.0}
              for destination in raw["connections"]]
    return dict(raw, events=events)


def closed_loop_row(controller_fmu: Path, folder: Path, steps: int = LOOP_STEPS) -> Row:
    """The SSP of the closed loop in every column, against our master with python-control."""
    from spinexo.cosim.diagram import diagram_from_dict
    from spinexo.cosim.ssp import export_ssp

    raw = closed_loop(controller_fmu, steps)
    ssp = folder / "closed_loop.ssp"
    export_ssp(diagram_from_dict(raw), ssp)
    native = closed_loop(None, steps)
    reference = run_spinexo(native, steps)
    row = Row("closed loop: sgp_plant + torso + sensors + exported controller (SSP, Jacobi)",
              "spinexo export-ssp", "2.0")
    row.cells["spinexo"] = _cell(reference, lambda: run_spinexo_ssp(ssp, steps))
    zeroed = _attempt(lambda: run_spinexo(zero_first_step(native), steps))
    if isinstance(zeroed, Cell):
        row.cells["fmpy"] = zeroed
    else:
        cell = _cell(zeroed, lambda: run_fmpy_ssp(ssp, raw, steps))
        if cell.ok:
            cell.detail += " against our master with zero inputs over the first step, as fmpy.ssp starts"
        row.cells["fmpy"] = cell
    row.cells["libcosim"] = _cell(reference, lambda: run_libcosim_ssp(ssp, steps))
    return row


def _attempt(run: Callable[[], Signals]) -> Signals | Cell:
    try:
        return run()
    except Exception as error:  # a cell reports any tool's failure instead of stopping the matrix
        return Cell("error", f"{type(error).__name__}: {error}".splitlines()[0][:200])


def _cell(reference: Signals, run: Callable[[], Signals]) -> Cell:
    result = _attempt(run)
    return result if isinstance(result, Cell) else compare(reference, result)


# --- the FMUs of the rows --------------------------------------------------------------------

def fmpy_template_fmu(out: Path) -> Path:
    """FMPy's template FMU (FMI 3.0: 1 parameter, 2 inputs, 2 outputs, 2 states) with a model in
    its empty ``fmi3DoStep``: x_i += h u_i, y_i = p0 x_i; compiled with FMPy's CMake build."""
    import subprocess
    import zipfile

    from fmpy.build import build_platform_binary
    from fmpy.template import create_fmu, generate_model_description
    from fmpy.util import create_zip_archive

    from spinexo.fmus.build import _output_to

    description = generate_model_description(n_parameters=1, n_inputs=2, n_outputs=2, n_states=2)
    description.modelVariables[1].start = "2.0"  # p0
    for variable in description.modelVariables[2:4]:  # u0, u1
        variable.start = "0.5"
    with tempfile.TemporaryDirectory(prefix="spinexo-template-") as tmp:
        source = Path(tmp) / "template.fmu"
        create_fmu(description, source)
        unzipped = Path(tmp) / "fmu"
        with zipfile.ZipFile(source) as archive:
            archive.extractall(unzipped)
        model_c = unzipped / "sources" / "model.c"
        text = model_c.read_text()
        head, _, rest = text.partition("fmi3Status fmi3DoStep(")
        signature, _, body = rest.partition("{")
        body = body[body.index("return fmi3OK;"):]
        model_c.write_text(head + "fmi3Status fmi3DoStep(" + signature + "{\n"
                           "    Model* model = (Model*)instance;\n"
                           "    model->x0 += communicationStepSize * model->u0;\n"
                           "    model->x1 += communicationStepSize * model->u1;\n"
                           "    model->y0 = model->p0 * model->x0;\n"
                           "    model->y1 = model->p0 * model->x1;\n"
                           "    model->time = currentCommunicationPoint + communicationStepSize;\n"
                           "    (void)noSetFMUStatePriorToCurrentPoint; (void)eventHandlingNeeded;\n"
                           "    (void)terminateSimulation; (void)earlyReturn; (void)lastSuccessfulTime;\n"
                           "    " + body)
        (Path(tmp) / "cmake").mkdir()
        log = out.with_suffix(".log")
        out.parent.mkdir(parents=True, exist_ok=True)
        try:
            with _output_to(log):  # CMake's output goes to a log next to the FMU
                build_platform_binary(unzipped, build_dir=Path(tmp) / "cmake")
        except (subprocess.CalledProcessError, FileNotFoundError) as error:
            raise SpinexoError(f"building FMPy's template FMU failed ({error}); see {log}", str(out)) from None
        create_zip_archive(out, unzipped)
    return out


def build_two_layer_torso(folder: Path) -> Path:
    """Build the example torso FMU with examples/torso_two_layer/build.py into ``folder``."""
    import importlib.util

    script = Path(__file__).resolve().parents[2] / "examples" / "torso_two_layer" / "build.py"
    spec = importlib.util.spec_from_file_location("spinexo_example_two_layer_build", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.build(folder)


@dataclass
class FmuRow:
    """A standalone row: ``reference(inputs)`` gives the signals to compare with (None: our
    master on this FMU)."""

    label: str
    made_by: str
    path: Path
    reference: Callable[[dict], Signals] | None = None


def build_rows(folder: Path) -> list[FmuRow]:
    """Every standalone row, building what needs building; an FMI 3.0 build is compared with our
    master's run of the FMI 2.0 build of the same sources, the exported controller with the
    python-control controller it was made from."""
    from spinexo.fmus import available, fmu_path
    from spinexo.interop.export_fmu import export_controller_fmu

    rows = []
    for name in available():
        fmi2 = fmu_path(name)
        rows.append(FmuRow(name, "spinexo (C, fmus/)", fmi2))
        rows.append(FmuRow(f"{name} (FMI 3.0 build)", "spinexo (C, fmus/)", fmu_path(name, fmi_version=3),
                           lambda inputs, fmi2=fmi2: run_spinexo(single_fmu(fmi2, inputs, STANDALONE_STEPS),
                                                                 STANDALONE_STEPS)))
    name, parameters = LOOP_CONTROLLER
    rows.append(FmuRow(f"exported controller: {name}", "spinexo export-fmu (pythonfmu)",
                       export_controller_fmu(name, parameters, folder / f"{name}.fmu"),
                       lambda inputs: controller_reference(name, parameters, inputs, STANDALONE_STEPS)))
    rows.append(FmuRow("two-layer torso (examples/torso_two_layer)", "pythonfmu", build_two_layer_torso(folder)))
    rows.append(FmuRow("FMPy template, x += h u, y = p x", "FMPy template + CMake",
                       fmpy_template_fmu(folder / "template.fmu")))
    return rows


def run_matrix(progress: Callable[[str], None] = lambda text: None) -> list[Row]:
    """Build every row's FMU in a temporary folder and run the whole matrix."""
    with tempfile.TemporaryDirectory(prefix="spinexo-matrix-") as tmp:
        folder = Path(tmp)
        specs = build_rows(folder)
        results = []
        for spec in specs:
            progress(f"row: {spec.label}")
            results.append(standalone_row(spec))
        progress("row: closed loop (SSP)")
        controller_fmu = next(spec.path for spec in specs if spec.made_by.startswith("spinexo export-fmu"))
        results.append(closed_loop_row(controller_fmu, folder))
    return results


# --- the table -------------------------------------------------------------------------------

_MARKS = {"equal": "✓", "close": "✓", "reference": "✓", "n/a": "–", "differs": "✗", "error": "✗"}


def render_table(rows: list[Row]) -> str:
    """The Markdown table of the matrix, with a line saying when and where it was made."""
    head = ["FMU / system", "made by", "FMI"] + list(COLUMNS.values())
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        cells = [f"{_MARKS[c.status]} {c.detail}" for c in (row.cells.get(k, Cell("error", "not run"))
                                                              for k in COLUMNS)]
        lines.append("| " + " | ".join([row.label, row.made_by, row.fmi] + cells) + " |")
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines.append("")
    lines.append(f"Generated by `spinexo interop-matrix` on {stamp}, {platform.node()} "
                 f"({platform.machine()}, Python {platform.python_version()}); {STANDALONE_STEPS} steps of "
                 f"{STEP * 1e3:g} ms per FMU, {LOOP_STEPS} for the closed loop; tolerance {TOLERANCE:g} "
                 "relative to 1 + |reference|.")
    return "\n".join(lines)


def write_table(path: Path, table: str) -> Path:
    """Replace what stands between the matrix markers of ``path`` by ``table``."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise SpinexoError(f"cannot read it: {error.strerror}", str(path)) from None
    if BEGIN not in text or END not in text:
        raise SpinexoError(f"no {BEGIN} ... {END} markers for the table", str(path))
    before, _, rest = text.partition(BEGIN)
    _, _, after = rest.partition(END)
    path.write_text(f"{before}{BEGIN}\n{table}\n{END}{after}", encoding="utf-8")
    return path
