/* How many equal fixed substeps a communication step of h takes with substeps of at most
 * max_step: ceil(h / max_step), where a ratio within 1e-9 of an integer counts as that integer
 * (so h = 1 ms with max_step = 0.1 ms takes 10 steps, not 11). */
#ifndef SPINEXO_SUBSTEPS_H
#define SPINEXO_SUBSTEPS_H

#include <math.h>

static inline long substep_count(double h, double max_step) {
    double ratio = h / max_step;
    double nearest = floor(ratio + 0.5);
    long n = (fabs(ratio - nearest) <= 1e-9 * nearest) ? (long)nearest : (long)ceil(ratio);
    return n < 1 ? 1 : n;
}

#endif
