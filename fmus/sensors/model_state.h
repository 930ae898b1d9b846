#ifndef MODEL_STATE_H
#define MODEL_STATE_H

#include <stdint.h>

typedef struct {
    uint64_t rng;              /* splitmix64 state, from the seed */
    double pot_offset[6];      /* part-to-part draws (V, relative) */
    double pot_gain[6];
    double fsr_gain[6];
    double pot_noise[6];       /* this step's noise samples (V) */
    double fsr_noise[6];
    double fsr_memory[6];      /* hysteresis: the force the sensor "remembers" (N) */
} ModelState;

#endif
