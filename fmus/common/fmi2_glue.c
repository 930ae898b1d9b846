/* FMI 2.0 co-simulation glue, written once for every spinexo FMU (see model_api.h).
 *
 * State machine (FMI 2.0.4, section 4.2.4): instantiated -> initialisation mode -> step mode
 * -> terminated; any fmi2Error moves the instance to the error state, from which only
 * fmi2SetFMUstate, fmi2Reset, fmi2Terminate, fmi2FreeInstance and the getters are accepted.
 *
 * Checks made here for every FMU: the GUID, the mode a variable may be set in (by causality and
 * variability), non-finite values (fmi2Error, naming the variable), parameter bounds from
 * fmu.toml (at the end of initialisation, naming the parameter), non-finite outputs after a
 * step. Outputs are computed lazily: setting an input marks them stale, the next getter
 * recomputes them (direct feedthrough).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define MODEL_VARIABLE_TABLES
#include "model_api.h"

typedef enum {
    MODE_INSTANTIATED, MODE_INITIALIZATION, MODE_STEP, MODE_TERMINATED, MODE_ERROR
} Mode;

/* Everything that get/set FMU state copies. */
typedef struct {
    Model model;
    int mode;
    int parameters_changed;
    int outputs_stale;
} Snapshot;

typedef struct {
    Snapshot now;
    fmi2CallbackFunctions callbacks;
    char name[128];
    int logging_on;
} Instance;

#define SERIAL_TAG_SIZE 64   /* the GUID, zero-padded, heads a serialised state */

/* ---- logging and errors ------------------------------------------------------------------ */

static void log_text(const Instance *inst, fmi2Status status, const char *category,
                     const char *text) {
    if (inst == NULL || inst->callbacks.logger == NULL) return;
    if (!inst->logging_on && status < fmi2Error) return;   /* errors are always logged */
    inst->callbacks.logger(inst->callbacks.componentEnvironment, inst->name, status, category,
                           "%s", text);
}

static void log_format(const Instance *inst, fmi2Status status, const char *category,
                       const char *format, ...) {
    char text[MODEL_MESSAGE_SIZE + 128];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    log_text(inst, status, category, text);
}

int model_fail(Model *m, const char *format, ...) {
    va_list args;
    va_start(args, format);
    vsnprintf(m->message, MODEL_MESSAGE_SIZE, format, args);
    va_end(args);
    return -1;
}

/* Log an error, enter the error state and return fmi2Error. */
static fmi2Status fail(Instance *inst, const char *function, const char *format, ...) {
    char text[MODEL_MESSAGE_SIZE];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    log_format(inst, fmi2Error, "logStatusError", "%s: %s", function, text);
    inst->now.mode = MODE_ERROR;
    return fmi2Error;
}

static fmi2Status fail_model(Instance *inst, const char *function) {
    return fail(inst, function, "%s", inst->now.model.message);
}

/* ---- memory ------------------------------------------------------------------------------ */

static void *allocate(const fmi2CallbackFunctions *cb, size_t size) {
    if (cb != NULL && cb->allocateMemory != NULL) return cb->allocateMemory(1, size);
    return calloc(1, size);
}

static void release(const fmi2CallbackFunctions *cb, void *pointer) {
    if (pointer == NULL) return;
    if (cb != NULL && cb->freeMemory != NULL) cb->freeMemory(pointer);
    else free(pointer);
}

/* ---- model bookkeeping ------------------------------------------------------------------- */

static void reset_variables(Snapshot *snap) {
    Model *m = &snap->model;
    memset(snap, 0, sizeof *snap);
    for (int k = 0; k < N_REAL; k++) m->r[k] = REAL_INFO[k].start;
    for (int k = 0; k < N_INTEGER; k++) m->i[k] = (int)INTEGER_INFO[k].start;
    for (int k = 0; k < N_BOOLEAN; k++) m->b[k] = (int)BOOLEAN_INFO[k].start;
    snap->mode = MODE_INSTANTIATED;
    snap->parameters_changed = 1;
    snap->outputs_stale = 1;
}

static int check_bounds(Model *m) {
    for (int k = 0; k < N_REAL; k++) {
        const VariableInfo *v = &REAL_INFO[k];
        if (v->causality == CAUSALITY_PARAMETER && !(m->r[k] >= v->min && m->r[k] <= v->max))
            return model_fail(m, "parameter %s = %g is outside its range [%g, %g]", v->name,
                              m->r[k], v->min, v->max);
    }
    for (int k = 0; k < N_INTEGER; k++) {
        const VariableInfo *v = &INTEGER_INFO[k];
        if (v->causality == CAUSALITY_PARAMETER && (m->i[k] < v->min || m->i[k] > v->max))
            return model_fail(m, "parameter %s = %d is outside its range [%g, %g]", v->name,
                              m->i[k], v->min, v->max);
    }
    return 0;
}

static int check_outputs(Model *m) {
    for (int k = 0; k < N_REAL; k++)
        if (REAL_INFO[k].causality == CAUSALITY_OUTPUT && !isfinite(m->r[k]))
            return model_fail(m, "output %s is not finite (%g) at t = %g s", REAL_INFO[k].name,
                              m->r[k], m->time);
    return 0;
}

/* Bring parameters, state and outputs up to date (initialisation and step mode). */
static fmi2Status refresh(Instance *inst, const char *function) {
    Snapshot *snap = &inst->now;
    Model *m = &snap->model;
    if (snap->mode != MODE_INITIALIZATION && snap->mode != MODE_STEP) return fmi2OK;
    if (snap->parameters_changed) {
        if (check_bounds(m) || model_check(m)) return fail_model(inst, function);
        if (snap->mode == MODE_INITIALIZATION && model_start(m)) return fail_model(inst, function);
        snap->parameters_changed = 0;
        snap->outputs_stale = 1;
    }
    if (snap->outputs_stale) {
        model_outputs(m);
        if (check_outputs(m)) return fail_model(inst, function);
        snap->outputs_stale = 0;
    }
    return fmi2OK;
}

static fmi2Status require_mode(Instance *inst, const char *function, unsigned allowed) {
    static const char *names[] = {"instantiated", "initialization mode", "step mode",
                                  "terminated", "error"};
    if (inst == NULL) return fmi2Error;
    if (allowed & (1u << inst->now.mode)) return fmi2OK;
    if (inst->now.mode == MODE_ERROR) {
        log_format(inst, fmi2Error, "logStatusError", "%s: not allowed in the error state",
                   function);
        return fmi2Error;
    }
    return fail(inst, function, "not allowed in %s", names[inst->now.mode]);
}

#define IN(mode) (1u << (mode))
#define LIVE (IN(MODE_INSTANTIATED) | IN(MODE_INITIALIZATION) | IN(MODE_STEP))
#define ANY (LIVE | IN(MODE_TERMINATED) | IN(MODE_ERROR))

/* May a variable with this causality/variability be set in the current mode? */
static const char *set_refusal(const Instance *inst, const VariableInfo *v) {
    int mode = inst->now.mode;
    if (v->causality == CAUSALITY_OUTPUT || v->causality == CAUSALITY_LOCAL)
        return "is not an input or a parameter";
    if (v->causality == CAUSALITY_PARAMETER && v->variability == VARIABILITY_FIXED &&
        mode == MODE_STEP)
        return "is a fixed parameter and cannot change after initialisation";
    return NULL;
}

static fmi2Status set_value(Instance *inst, const char *function, const VariableInfo *v,
                            double value, double *slot) {
    const char *refusal = set_refusal(inst, v);
    if (refusal) return fail(inst, function, "variable %s %s", v->name, refusal);
    if (!isfinite(value)) return fail(inst, function, "variable %s set to %g, which is not finite",
                                      v->name, value);
    *slot = value;
    if (v->causality == CAUSALITY_PARAMETER) inst->now.parameters_changed = 1;
    inst->now.outputs_stale = 1;
    return fmi2OK;
}

/* ---- inquiry ----------------------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Instance *inst = (Instance *)c;
    (void)nCategories;
    (void)categories;
    if (inst == NULL) return fmi2Error;
    inst->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
}

/* ---- creation and destruction ------------------------------------------------------------ */

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Instance probe;
    (void)fmuResourceLocation;
    (void)visible;
    memset(&probe, 0, sizeof probe);
    if (functions != NULL) probe.callbacks = *functions;
    snprintf(probe.name, sizeof probe.name, "%s", instanceName ? instanceName : MODEL_IDENTIFIER);
    if (fmuType != fmi2CoSimulation) {
        log_text(&probe, fmi2Error, "logStatusError",
                 "fmi2Instantiate: " MODEL_IDENTIFIER " supports co-simulation only");
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, MODEL_GUID) != 0) {
        log_format(&probe, fmi2Error, "logStatusError",
                   "fmi2Instantiate: GUID %s does not match this binary's " MODEL_GUID,
                   fmuGUID ? fmuGUID : "(null)");
        return NULL;
    }
    Instance *inst = (Instance *)allocate(functions, sizeof(Instance));
    if (inst == NULL) return NULL;
    memcpy(inst, &probe, sizeof probe);
    inst->logging_on = loggingOn ? 1 : 0;
    reset_variables(&inst->now);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (inst == NULL) return;
    fmi2CallbackFunctions callbacks = inst->callbacks;
    release(&callbacks, inst);
}

/* ---- initialisation, termination, reset -------------------------------------------------- */

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime) {
    Instance *inst = (Instance *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (require_mode(inst, "fmi2SetupExperiment", IN(MODE_INSTANTIATED))) return fmi2Error;
    if (!isfinite(startTime)) return fail(inst, "fmi2SetupExperiment", "start time is not finite");
    inst->now.model.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (require_mode(inst, "fmi2EnterInitializationMode", IN(MODE_INSTANTIATED))) return fmi2Error;
    inst->now.mode = MODE_INITIALIZATION;
    inst->now.parameters_changed = 1;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (require_mode(inst, "fmi2ExitInitializationMode", IN(MODE_INITIALIZATION)))
        return fmi2Error;
    if (refresh(inst, "fmi2ExitInitializationMode") != fmi2OK) return fmi2Error;
    inst->now.mode = MODE_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (inst == NULL) return fmi2Error;
    inst->now.mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (inst == NULL) return fmi2Error;
    reset_variables(&inst->now);
    return fmi2OK;
}

/* ---- getting and setting variables ------------------------------------------------------- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    if (require_mode(inst, "fmi2GetReal", ANY)) return fmi2Error;
    if (refresh(inst, "fmi2GetReal") != fmi2OK) return fmi2Error;
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] >= N_REAL) return fail(inst, "fmi2GetReal", "no Real variable has value reference %u", vr[k]);
        value[k] = inst->now.model.r[vr[k]];
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    Instance *inst = (Instance *)c;
    if (require_mode(inst, "fmi2GetInteger", ANY)) return fmi2Error;
    if (refresh(inst, "fmi2GetInteger") != fmi2OK) return fmi2Error;
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] < VR_INTEGER_OFFSET || vr[k] >= VR_INTEGER_OFFSET + N_INTEGER)
            return fail(inst, "fmi2GetInteger", "no Integer variable has value reference %u", vr[k]);
        value[k] = inst->now.model.i[vr[k] - VR_INTEGER_OFFSET];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    Instance *inst = (Instance *)c;
    if (require_mode(inst, "fmi2GetBoolean", ANY)) return fmi2Error;
    if (refresh(inst, "fmi2GetBoolean") != fmi2OK) return fmi2Error;
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] < VR_BOOLEAN_OFFSET || vr[k] >= VR_BOOLEAN_OFFSET + N_BOOLEAN)
            return fail(inst, "fmi2GetBoolean", "no Boolean variable has value reference %u", vr[k]);
        value[k] = inst->now.model.b[vr[k] - VR_BOOLEAN_OFFSET] ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    Instance *inst = (Instance *)c;
    (void)vr;
    (void)value;
    if (require_mode(inst, "fmi2GetString", ANY)) return fmi2Error;
    return nvr == 0 ? fmi2OK : fail(inst, "fmi2GetString", "this FMU has no String variables");
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    if (require_mode(inst, "fmi2SetReal", LIVE)) return fmi2Error;
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] >= N_REAL) return fail(inst, "fmi2SetReal", "no Real variable has value reference %u", vr[k]);
        if (set_value(inst, "fmi2SetReal", &REAL_INFO[vr[k]], value[k],
                      &inst->now.model.r[vr[k]]) != fmi2OK)
            return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    Instance *inst = (Instance *)c;
    if (require_mode(inst, "fmi2SetInteger", LIVE)) return fmi2Error;
    for (size_t k = 0; k < nvr; k++) {
        double slot;
        if (vr[k] < VR_INTEGER_OFFSET || vr[k] >= VR_INTEGER_OFFSET + N_INTEGER)
            return fail(inst, "fmi2SetInteger", "no Integer variable has value reference %u", vr[k]);
        if (set_value(inst, "fmi2SetInteger", &INTEGER_INFO[vr[k] - VR_INTEGER_OFFSET], value[k],
                      &slot) != fmi2OK)
            return fmi2Error;
        inst->now.model.i[vr[k] - VR_INTEGER_OFFSET] = value[k];
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    Instance *inst = (Instance *)c;
    if (require_mode(inst, "fmi2SetBoolean", LIVE)) return fmi2Error;
    for (size_t k = 0; k < nvr; k++) {
        double slot;
        if (vr[k] < VR_BOOLEAN_OFFSET || vr[k] >= VR_BOOLEAN_OFFSET + N_BOOLEAN)
            return fail(inst, "fmi2SetBoolean", "no Boolean variable has value reference %u", vr[k]);
        if (set_value(inst, "fmi2SetBoolean", &BOOLEAN_INFO[vr[k] - VR_BOOLEAN_OFFSET],
                      value[k] ? 1.0 : 0.0, &slot) != fmi2OK)
            return fmi2Error;
        inst->now.model.b[vr[k] - VR_BOOLEAN_OFFSET] = value[k] ? 1 : 0;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    Instance *inst = (Instance *)c;
    (void)vr;
    (void)value;
    if (require_mode(inst, "fmi2SetString", LIVE)) return fmi2Error;
    return nvr == 0 ? fmi2OK : fail(inst, "fmi2SetString", "this FMU has no String variables");
}

/* ---- FMU state --------------------------------------------------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *inst = (Instance *)c;
    if (inst == NULL || FMUstate == NULL) return fmi2Error;
    if (*FMUstate == NULL) {
        *FMUstate = allocate(&inst->callbacks, sizeof(Snapshot));
        if (*FMUstate == NULL) return fail(inst, "fmi2GetFMUstate", "out of memory");
    }
    memcpy(*FMUstate, &inst->now, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    Instance *inst = (Instance *)c;
    if (inst == NULL) return fmi2Error;
    if (FMUstate == NULL) return fail(inst, "fmi2SetFMUstate", "the state is NULL");
    memcpy(&inst->now, FMUstate, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *inst = (Instance *)c;
    if (inst == NULL || FMUstate == NULL) return fmi2Error;
    release(&inst->callbacks, *FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    (void)c;
    (void)FMUstate;
    if (size == NULL) return fmi2Error;
    *size = SERIAL_TAG_SIZE + sizeof(Snapshot);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    Instance *inst = (Instance *)c;
    if (inst == NULL) return fmi2Error;
    if (FMUstate == NULL || size < SERIAL_TAG_SIZE + sizeof(Snapshot))
        return fail(inst, "fmi2SerializeFMUstate", "no state, or a buffer of %zu bytes is too small",
                    size);
    memset(serializedState, 0, SERIAL_TAG_SIZE);
    memcpy(serializedState, MODEL_GUID, strlen(MODEL_GUID));
    memcpy(serializedState + SERIAL_TAG_SIZE, FMUstate, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Instance *inst = (Instance *)c;
    char tag[SERIAL_TAG_SIZE];
    if (inst == NULL || FMUstate == NULL) return fmi2Error;
    memset(tag, 0, sizeof tag);
    memcpy(tag, MODEL_GUID, strlen(MODEL_GUID));
    if (size != SERIAL_TAG_SIZE + sizeof(Snapshot) || memcmp(serializedState, tag, SERIAL_TAG_SIZE))
        return fail(inst, "fmi2DeSerializeFMUstate",
                    "the %zu bytes are not a serialised state of this FMU (" MODEL_GUID ")", size);
    if (*FMUstate == NULL) {
        *FMUstate = allocate(&inst->callbacks, sizeof(Snapshot));
        if (*FMUstate == NULL) return fail(inst, "fmi2DeSerializeFMUstate", "out of memory");
    }
    memcpy(*FMUstate, serializedState + SERIAL_TAG_SIZE, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown;
    (void)dvUnknown;
    if (c == NULL) return fmi2Error;
    return fail((Instance *)c, "fmi2GetDirectionalDerivative", "not provided by this FMU");
}

/* ---- co-simulation ----------------------------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    if (c == NULL) return fmi2Error;
    return fail((Instance *)c, "fmi2SetRealInputDerivatives",
                "this FMU does not interpolate inputs (canInterpolateInputs = false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    if (c == NULL) return fmi2Error;
    return fail((Instance *)c, "fmi2GetRealOutputDerivatives",
                "this FMU provides no output derivatives (maxOutputDerivativeOrder = 0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *inst = (Instance *)c;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (require_mode(inst, "fmi2DoStep", IN(MODE_STEP))) return fmi2Error;
    if (!isfinite(currentCommunicationPoint) || !(communicationStepSize >= 0.0) ||
        !isfinite(communicationStepSize))
        return fail(inst, "fmi2DoStep", "communication point %g and step %g must be finite, the "
                    "step not negative", currentCommunicationPoint, communicationStepSize);
    if (refresh(inst, "fmi2DoStep") != fmi2OK) return fmi2Error;
    Model *m = &inst->now.model;
    m->time = currentCommunicationPoint;
    if (communicationStepSize > 0.0 && model_step(m, communicationStepSize))
        return fail_model(inst, "fmi2DoStep");
    m->time = currentCommunicationPoint + communicationStepSize;
    inst->now.outputs_stale = 1;
    return refresh(inst, "fmi2DoStep");
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    if (c == NULL) return fmi2Error;
    return fail((Instance *)c, "fmi2CancelStep", "doStep is synchronous; nothing to cancel");
}

static fmi2Status no_status(fmi2Component c, const char *function) {
    if (c == NULL) return fmi2Error;
    log_format((Instance *)c, fmi2Discard, "logStatusDiscard",
               "%s: doStep is synchronous; there is no pending status", function);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStatus");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Instance *inst = (Instance *)c;
    if (inst != NULL && s == fmi2LastSuccessfulTime && value != NULL) {
        *value = inst->now.model.time;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetRealStatus");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetBooleanStatus");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStringStatus");
}
