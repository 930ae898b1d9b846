/* The interface between one FMU's model code and the FMI glue (fmi2_glue.c, fmi3_glue.c).
 *
 * The glue is written once for every FMU; each FMU supplies
 *   - model_variables.h  generated at build time from the FMU's fmu.toml by spinexo.fmus:
 *                        counts, value references (VR_<name>, first element of an array),
 *                        start values, causality and bounds of every variable, the GUID;
 *   - model_state.h      defines ModelState, the model's own plain-data state (no pointers);
 *   - model.c            the four functions declared below.
 *
 * Everything an instance holds lives in one plain struct (Model), so that FMU state get/set
 * and serialisation are a byte copy. Variables are stored in arrays indexed by value
 * reference: m->r[VR_x] for Real, m->i[VR_n - VR_INTEGER_OFFSET] for Integer (use the I()
 * macro), m->b[...] for Boolean (B()). The value references of the three types do not overlap,
 * as FMI 3.0 requires.
 */
#ifndef SPINEXO_MODEL_API_H
#define SPINEXO_MODEL_API_H

#include <stddef.h>

enum { CAUSALITY_PARAMETER = 0, CAUSALITY_INPUT = 1, CAUSALITY_OUTPUT = 2, CAUSALITY_LOCAL = 3 };
enum { VARIABILITY_FIXED = 0, VARIABILITY_TUNABLE = 1, VARIABILITY_DISCRETE = 2,
       VARIABILITY_CONTINUOUS = 3 };

typedef struct {
    const char *name;
    unsigned char causality;
    unsigned char variability;
    double start;
    double min;
    double max;
} VariableInfo;

#include "model_variables.h"
#include "model_state.h"

#define MODEL_MESSAGE_SIZE 512

typedef struct {
    double r[N_REAL + 1];          /* +1: C has no empty arrays */
    int i[N_INTEGER + 1];
    int b[N_BOOLEAN + 1];
    ModelState s;
    double time;
    char message[MODEL_MESSAGE_SIZE];   /* the last error, set by model_fail */
} Model;

#define I(vr) (m->i[(vr) - VR_INTEGER_OFFSET])
#define B(vr) (m->b[(vr) - VR_BOOLEAN_OFFSET])

/* Provided by each FMU's model.c. Return 0 on success; on failure return model_fail(...). */

/* Check the parameters (called before the first output in initialisation mode, again whenever
 * a parameter changes). The generic bounds min/max of fmu.toml are checked by the glue before;
 * this checks what the bounds cannot say (strict positivity, a pose inside the stroke...). */
int model_check(Model *m);

/* Set the model's state from the parameters (initialisation mode; also after a parameter
 * change in initialisation mode). Called only after model_check succeeded. */
int model_start(Model *m);

/* Compute every output from the state, the inputs and the parameters. */
void model_outputs(Model *m);

/* Advance the state by h seconds with the inputs held constant (m->time is the start). */
int model_step(Model *m, double h);

/* Provided by the glue: format the error message into m->message and return -1. The message
 * should name the variable at fault. */
int model_fail(Model *m, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#endif
