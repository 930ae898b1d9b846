/* See glue_core.h. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#define MODEL_VARIABLE_TABLES
#include "glue_core.h"

int model_fail(Model *m, const char *format, ...) {
    va_list args;
    va_start(args, format);
    vsnprintf(m->message, MODEL_MESSAGE_SIZE, format, args);
    va_end(args);
    return -1;
}

void core_log(const Core *core, int level, const char *format, ...) {
    char text[MODEL_MESSAGE_SIZE + 128];
    va_list args;
    if (core->log == NULL || (!core->logging_on && level < 2)) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    core->log(core->glue, level, text);
}

int core_fail(Core *core, const char *function, const char *format, ...) {
    char text[MODEL_MESSAGE_SIZE];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    core_log(core, 2, "%s: %s", function, text);
    core->now.mode = MODE_ERROR;
    return -1;
}

static int fail_model(Core *core, const char *function) {
    return core_fail(core, function, "%s", core->now.model.message);
}

void core_reset(Core *core) {
    Snapshot *snap = &core->now;
    Model *m = &snap->model;
    memset(snap, 0, sizeof *snap);
    for (int k = 0; k < N_REAL; k++) m->r[k] = REAL_INFO[k].start;
    for (int k = 0; k < N_INTEGER; k++) m->i[k] = (int)INTEGER_INFO[k].start;
    for (int k = 0; k < N_BOOLEAN; k++) m->b[k] = (int)BOOLEAN_INFO[k].start;
    snap->mode = MODE_INSTANTIATED;
    snap->parameters_changed = 1;
    snap->outputs_stale = 1;
}

void core_init(Core *core, CoreLogger *log, void *glue, int logging_on) {
    core->log = log;
    core->glue = glue;
    core->logging_on = logging_on;
    core_reset(core);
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

int core_refresh(Core *core, const char *function) {
    Snapshot *snap = &core->now;
    Model *m = &snap->model;
    if (snap->mode != MODE_INITIALIZATION && snap->mode != MODE_STEP) return 0;
    if (snap->parameters_changed) {
        if (check_bounds(m) || model_check(m)) return fail_model(core, function);
        if (snap->mode == MODE_INITIALIZATION && model_start(m)) return fail_model(core, function);
        snap->parameters_changed = 0;
        snap->outputs_stale = 1;
    }
    if (snap->outputs_stale) {
        model_outputs(m);
        if (check_outputs(m)) return fail_model(core, function);
        snap->outputs_stale = 0;
    }
    return 0;
}

int core_require(Core *core, const char *function, unsigned allowed) {
    static const char *names[] = {"instantiated", "initialization mode", "step mode",
                                  "terminated", "error"};
    if (allowed & IN(core->now.mode)) return 0;
    if (core->now.mode == MODE_ERROR) {
        core_log(core, 2, "%s: not allowed in the error state", function);
        return -1;
    }
    return core_fail(core, function, "not allowed in %s", names[core->now.mode]);
}

int core_enter_initialization(Core *core, const char *function, double start_time) {
    if (core_require(core, function, IN(MODE_INSTANTIATED))) return -1;
    if (!isfinite(start_time)) return core_fail(core, function, "start time is not finite");
    core->now.model.time = start_time;
    core->now.mode = MODE_INITIALIZATION;
    core->now.parameters_changed = 1;
    return 0;
}

int core_exit_initialization(Core *core, const char *function) {
    if (core_require(core, function, IN(MODE_INITIALIZATION))) return -1;
    if (core_refresh(core, function)) return -1;
    core->now.mode = MODE_STEP;
    return 0;
}

int core_do_step(Core *core, const char *function, double time, double step) {
    if (core_require(core, function, IN(MODE_STEP))) return -1;
    if (!isfinite(time) || !(step >= 0.0) || !isfinite(step))
        return core_fail(core, function, "communication point %g and step %g must be finite, the "
                         "step not negative", time, step);
    if (core_refresh(core, function)) return -1;
    Model *m = &core->now.model;
    m->time = time;
    if (step > 0.0 && model_step(m, step)) return fail_model(core, function);
    m->time = time + step;
    core->now.outputs_stale = 1;
    return core_refresh(core, function);
}

/* ---- variables --------------------------------------------------------------------------- */

static const VariableInfo *lookup(Core *core, const char *function, unsigned vr, unsigned first,
                                  int count, const VariableInfo *table, const char *type) {
    if (vr < first || vr >= first + (unsigned)count) {
        core_fail(core, function, "no %s variable has value reference %u", type, vr);
        return NULL;
    }
    return &table[vr - first];
}

static int may_set(Core *core, const char *function, const VariableInfo *v, double value) {
    if (v->causality == CAUSALITY_OUTPUT || v->causality == CAUSALITY_LOCAL)
        return core_fail(core, function, "variable %s is not an input or a parameter", v->name);
    if (v->causality == CAUSALITY_PARAMETER && v->variability == VARIABILITY_FIXED &&
        core->now.mode == MODE_STEP)
        return core_fail(core, function,
                         "variable %s is a fixed parameter and cannot change after initialisation",
                         v->name);
    if (!isfinite(value))
        return core_fail(core, function, "variable %s set to %g, which is not finite", v->name, value);
    if (v->causality == CAUSALITY_PARAMETER) core->now.parameters_changed = 1;
    core->now.outputs_stale = 1;
    return 0;
}

int core_prepare_get(Core *core, const char *function) {
    return core_require(core, function, ANY) || core_refresh(core, function);
}

int core_get_real(Core *core, const char *function, unsigned vr, double *value) {
    if (!lookup(core, function, vr, 0, N_REAL, REAL_INFO, "Real/Float64")) return -1;
    *value = core->now.model.r[vr];
    return 0;
}

int core_get_integer(Core *core, const char *function, unsigned vr, long long *value) {
    if (!lookup(core, function, vr, VR_INTEGER_OFFSET, N_INTEGER, INTEGER_INFO, "Integer/Int32"))
        return -1;
    *value = core->now.model.i[vr - VR_INTEGER_OFFSET];
    return 0;
}

int core_get_boolean(Core *core, const char *function, unsigned vr, int *value) {
    if (!lookup(core, function, vr, VR_BOOLEAN_OFFSET, N_BOOLEAN, BOOLEAN_INFO, "Boolean")) return -1;
    *value = core->now.model.b[vr - VR_BOOLEAN_OFFSET] != 0;
    return 0;
}

int core_set_real(Core *core, const char *function, unsigned vr, double value) {
    const VariableInfo *v = lookup(core, function, vr, 0, N_REAL, REAL_INFO, "Real/Float64");
    if (!v || may_set(core, function, v, value)) return -1;
    core->now.model.r[vr] = value;
    return 0;
}

int core_set_integer(Core *core, const char *function, unsigned vr, long long value) {
    const VariableInfo *v = lookup(core, function, vr, VR_INTEGER_OFFSET, N_INTEGER, INTEGER_INFO,
                                   "Integer/Int32");
    if (!v || may_set(core, function, v, (double)value)) return -1;
    core->now.model.i[vr - VR_INTEGER_OFFSET] = (int)value;
    return 0;
}

int core_set_boolean(Core *core, const char *function, unsigned vr, int value) {
    const VariableInfo *v = lookup(core, function, vr, VR_BOOLEAN_OFFSET, N_BOOLEAN, BOOLEAN_INFO,
                                   "Boolean");
    if (!v || may_set(core, function, v, value ? 1.0 : 0.0)) return -1;
    core->now.model.b[vr - VR_BOOLEAN_OFFSET] = value ? 1 : 0;
    return 0;
}

int core_no_strings(Core *core, const char *function, size_t count) {
    return count == 0 ? 0 : core_fail(core, function, "this FMU has no variables of this type");
}

/* ---- serialisation ----------------------------------------------------------------------- */

size_t core_serialized_size(void) { return SERIAL_TAG_SIZE + sizeof(Snapshot); }

void core_serialize(const Snapshot *snapshot, unsigned char *buffer) {
    memset(buffer, 0, SERIAL_TAG_SIZE);
    memcpy(buffer, MODEL_GUID, strlen(MODEL_GUID));
    memcpy(buffer + SERIAL_TAG_SIZE, snapshot, sizeof(Snapshot));
}

int core_deserialize(Core *core, const char *function, const unsigned char *buffer, size_t size,
                     Snapshot *snapshot) {
    char tag[SERIAL_TAG_SIZE];
    memset(tag, 0, sizeof tag);
    memcpy(tag, MODEL_GUID, strlen(MODEL_GUID));
    if (size != core_serialized_size() || memcmp(buffer, tag, SERIAL_TAG_SIZE))
        return core_fail(core, function,
                         "the %zu bytes are not a serialised state of this FMU (" MODEL_GUID ")", size);
    memcpy(snapshot, buffer + SERIAL_TAG_SIZE, sizeof(Snapshot));
    return 0;
}
