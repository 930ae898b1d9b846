/* The part of the FMI glue that does not depend on the FMI version (fmi2_glue.c and
 * fmi3_glue.c are thin mappings onto it): the instance's modes, setting and getting variables
 * with their checks, bringing outputs up to date, stepping, state snapshots and serialisation.
 *
 * Modes (FMI 2.0.4 section 4.2.4, FMI 3.0 section 4.2): instantiated -> initialisation ->
 * step -> terminated; any error moves the instance to the error state, from which only state
 * restore, reset, terminate, free and the getters are accepted. Functions return 0 on success
 * and -1 on an error (already logged, instance in the error state).
 */
#ifndef SPINEXO_GLUE_CORE_H
#define SPINEXO_GLUE_CORE_H

#include <stddef.h>

#include "model_api.h"

typedef enum {
    MODE_INSTANTIATED, MODE_INITIALIZATION, MODE_STEP, MODE_TERMINATED, MODE_ERROR
} Mode;

#define IN(mode) (1u << (mode))
#define LIVE (IN(MODE_INSTANTIATED) | IN(MODE_INITIALIZATION) | IN(MODE_STEP))
#define ANY (LIVE | IN(MODE_TERMINATED) | IN(MODE_ERROR))

/* Everything that get/set FMU state copies. */
typedef struct {
    Model model;
    int mode;
    int parameters_changed;
    int outputs_stale;
} Snapshot;

/* level: 0 information, 1 warning, 2 error (errors are logged even with logging off) */
typedef void CoreLogger(void *glue, int level, const char *text);

typedef struct {
    Snapshot now;
    int logging_on;
    CoreLogger *log;
    void *glue;          /* handed back to log: the version-specific instance */
} Core;

#define SERIAL_TAG_SIZE 64   /* the GUID, zero-padded, heads a serialised state */

void core_init(Core *core, CoreLogger *log, void *glue, int logging_on);
void core_reset(Core *core);
void core_log(const Core *core, int level, const char *format, ...);
int core_fail(Core *core, const char *function, const char *format, ...);
int core_require(Core *core, const char *function, unsigned allowed);
int core_refresh(Core *core, const char *function);

int core_enter_initialization(Core *core, const char *function, double start_time);
int core_exit_initialization(Core *core, const char *function);
int core_do_step(Core *core, const char *function, double time, double step);

/* Getters and setters of one variable by value reference (type checked); a batch of gets
 * starts with core_prepare_get (mode check, outputs brought up to date). */
int core_prepare_get(Core *core, const char *function);
int core_get_real(Core *core, const char *function, unsigned vr, double *value);
int core_get_integer(Core *core, const char *function, unsigned vr, long long *value);
int core_get_boolean(Core *core, const char *function, unsigned vr, int *value);
int core_set_real(Core *core, const char *function, unsigned vr, double value);
int core_set_integer(Core *core, const char *function, unsigned vr, long long value);
int core_set_boolean(Core *core, const char *function, unsigned vr, int value);
int core_no_strings(Core *core, const char *function, size_t count);

size_t core_serialized_size(void);
void core_serialize(const Snapshot *snapshot, unsigned char *buffer);
int core_deserialize(Core *core, const char *function, const unsigned char *buffer, size_t size,
                     Snapshot *snapshot);

#endif
