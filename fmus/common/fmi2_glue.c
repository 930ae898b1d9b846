/* FMI 2.0 co-simulation glue, written once for every spinexo FMU: a mapping of the FMI 2.0 API
 * onto glue_core.h (modes, checks, stepping, state), which is shared with the FMI 3.0 glue. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "glue_core.h"

typedef struct {
    Core core;
    fmi2CallbackFunctions callbacks;
    char name[128];
} Instance;

#define CORE(c) (&((Instance *)(c))->core)
#define STATUS(result) ((result) ? fmi2Error : fmi2OK)

static void log_to_host(void *glue, int level, const char *text) {
    Instance *inst = (Instance *)glue;
    static const fmi2Status status[] = {fmi2OK, fmi2Warning, fmi2Error};
    static const char *category[] = {"logEvents", "logStatusWarning", "logStatusError"};
    if (inst->callbacks.logger != NULL)
        inst->callbacks.logger(inst->callbacks.componentEnvironment, inst->name, status[level],
                               category[level], "%s", text);
}

static void *allocate(const fmi2CallbackFunctions *cb, size_t size) {
    if (cb != NULL && cb->allocateMemory != NULL) return cb->allocateMemory(1, size);
    return calloc(1, size);
}

static void release(const fmi2CallbackFunctions *cb, void *pointer) {
    if (pointer == NULL) return;
    if (cb != NULL && cb->freeMemory != NULL) cb->freeMemory(pointer);
    else free(pointer);
}

/* ---- inquiry, creation, destruction ------------------------------------------------------ */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    (void)nCategories;
    (void)categories;
    if (c == NULL) return fmi2Error;
    CORE(c)->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
}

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
    probe.core.log = log_to_host;
    probe.core.glue = &probe;
    if (fmuType != fmi2CoSimulation) {
        core_log(&probe.core, 2, "fmi2Instantiate: " MODEL_IDENTIFIER " supports co-simulation only");
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, MODEL_GUID) != 0) {
        core_log(&probe.core, 2, "fmi2Instantiate: GUID %s does not match this binary's " MODEL_GUID,
                 fmuGUID ? fmuGUID : "(null)");
        return NULL;
    }
    Instance *inst = (Instance *)allocate(functions, sizeof(Instance));
    if (inst == NULL) return NULL;
    memcpy(inst, &probe, sizeof probe);
    core_init(&inst->core, log_to_host, inst, loggingOn ? 1 : 0);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    if (c == NULL) return;
    fmi2CallbackFunctions callbacks = ((Instance *)c)->callbacks;
    release(&callbacks, c);
}

/* ---- initialisation, termination, reset -------------------------------------------------- */

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime) {
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (c == NULL || core_require(CORE(c), "fmi2SetupExperiment", IN(MODE_INSTANTIATED)))
        return fmi2Error;
    CORE(c)->now.model.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    if (c == NULL) return fmi2Error;
    return STATUS(core_enter_initialization(CORE(c), "fmi2EnterInitializationMode",
                                            CORE(c)->now.model.time));
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    if (c == NULL) return fmi2Error;
    return STATUS(core_exit_initialization(CORE(c), "fmi2ExitInitializationMode"));
}

fmi2Status fmi2Terminate(fmi2Component c) {
    if (c == NULL) return fmi2Error;
    CORE(c)->now.mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    if (c == NULL) return fmi2Error;
    core_reset(CORE(c));
    return fmi2OK;
}

/* ---- getting and setting variables ------------------------------------------------------- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    if (c == NULL || core_prepare_get(CORE(c), "fmi2GetReal")) return fmi2Error;
    for (size_t k = 0; k < nvr; k++)
        if (core_get_real(CORE(c), "fmi2GetReal", vr[k], &value[k])) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    if (c == NULL || core_prepare_get(CORE(c), "fmi2GetInteger")) return fmi2Error;
    for (size_t k = 0; k < nvr; k++) {
        long long v;
        if (core_get_integer(CORE(c), "fmi2GetInteger", vr[k], &v)) return fmi2Error;
        value[k] = (fmi2Integer)v;
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    if (c == NULL || core_prepare_get(CORE(c), "fmi2GetBoolean")) return fmi2Error;
    for (size_t k = 0; k < nvr; k++) {
        int v;
        if (core_get_boolean(CORE(c), "fmi2GetBoolean", vr[k], &v)) return fmi2Error;
        value[k] = v ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    (void)vr; (void)value;
    if (c == NULL || core_require(CORE(c), "fmi2GetString", ANY)) return fmi2Error;
    return STATUS(core_no_strings(CORE(c), "fmi2GetString", nvr));
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    if (c == NULL || core_require(CORE(c), "fmi2SetReal", LIVE)) return fmi2Error;
    for (size_t k = 0; k < nvr; k++)
        if (core_set_real(CORE(c), "fmi2SetReal", vr[k], value[k])) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    if (c == NULL || core_require(CORE(c), "fmi2SetInteger", LIVE)) return fmi2Error;
    for (size_t k = 0; k < nvr; k++)
        if (core_set_integer(CORE(c), "fmi2SetInteger", vr[k], value[k])) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    if (c == NULL || core_require(CORE(c), "fmi2SetBoolean", LIVE)) return fmi2Error;
    for (size_t k = 0; k < nvr; k++)
        if (core_set_boolean(CORE(c), "fmi2SetBoolean", vr[k], value[k] != fmi2False)) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    (void)vr; (void)value;
    if (c == NULL || core_require(CORE(c), "fmi2SetString", LIVE)) return fmi2Error;
    return STATUS(core_no_strings(CORE(c), "fmi2SetString", nvr));
}

/* ---- FMU state --------------------------------------------------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    if (c == NULL || FMUstate == NULL) return fmi2Error;
    if (*FMUstate == NULL) {
        *FMUstate = allocate(&((Instance *)c)->callbacks, sizeof(Snapshot));
        if (*FMUstate == NULL) return STATUS(core_fail(CORE(c), "fmi2GetFMUstate", "out of memory"));
    }
    memcpy(*FMUstate, &CORE(c)->now, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    if (c == NULL) return fmi2Error;
    if (FMUstate == NULL) return STATUS(core_fail(CORE(c), "fmi2SetFMUstate", "the state is NULL"));
    memcpy(&CORE(c)->now, FMUstate, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    if (c == NULL || FMUstate == NULL) return fmi2Error;
    release(&((Instance *)c)->callbacks, *FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    (void)c; (void)FMUstate;
    if (size == NULL) return fmi2Error;
    *size = core_serialized_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    if (c == NULL) return fmi2Error;
    if (FMUstate == NULL || size < core_serialized_size())
        return STATUS(core_fail(CORE(c), "fmi2SerializeFMUstate",
                                "no state, or a buffer of %zu bytes is too small", size));
    core_serialize((const Snapshot *)FMUstate, (unsigned char *)serializedState);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Snapshot snapshot;
    if (c == NULL || FMUstate == NULL) return fmi2Error;
    if (core_deserialize(CORE(c), "fmi2DeSerializeFMUstate", (const unsigned char *)serializedState,
                         size, &snapshot))
        return fmi2Error;
    if (*FMUstate == NULL) {
        *FMUstate = allocate(&((Instance *)c)->callbacks, sizeof(Snapshot));
        if (*FMUstate == NULL)
            return STATUS(core_fail(CORE(c), "fmi2DeSerializeFMUstate", "out of memory"));
    }
    memcpy(*FMUstate, &snapshot, sizeof(Snapshot));
    return fmi2OK;
}

/* ---- what this FMU does not provide ------------------------------------------------------ */

static fmi2Status unsupported(fmi2Component c, const char *function, const char *why) {
    if (c == NULL) return fmi2Error;
    return STATUS(core_fail(CORE(c), function, "%s", why));
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown;
    (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative", "not provided by this FMU");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives",
                       "this FMU does not interpolate inputs (canInterpolateInputs = false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives",
                       "this FMU provides no output derivatives (maxOutputDerivativeOrder = 0)");
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return unsupported(c, "fmi2CancelStep", "doStep is synchronous; nothing to cancel");
}

/* ---- co-simulation ----------------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL) return fmi2Error;
    return STATUS(core_do_step(CORE(c), "fmi2DoStep", currentCommunicationPoint,
                               communicationStepSize));
}

static fmi2Status no_status(fmi2Component c, const char *function) {
    if (c == NULL) return fmi2Error;
    core_log(CORE(c), 1, "%s: doStep is synchronous; there is no pending status", function);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStatus");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    if (c != NULL && s == fmi2LastSuccessfulTime && value != NULL) {
        *value = CORE(c)->now.model.time;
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
