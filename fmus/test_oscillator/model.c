/* m x'' + c x' + k x = u with classical RK4 (no direct feedthrough). */
#include "model_api.h"
#include "substeps.h"

#define LIMIT_STEPS 10000000L   /* refuse a doStep that would take more substeps than this */

int model_check(Model *m) {
    if (!(m->r[VR_m] > 0.0)) return model_fail(m, "parameter m = %g must be positive", m->r[VR_m]);
    if (!(m->r[VR_internal_step] > 0.0))
        return model_fail(m, "parameter internal_step = %g must be positive", m->r[VR_internal_step]);
    return 0;
}

int model_start(Model *m) {
    m->s.x = m->r[VR_x0];
    m->s.v = m->r[VR_v0];
    return 0;
}

void model_outputs(Model *m) {
    m->r[VR_x] = m->s.x;
    m->r[VR_v] = m->s.v;
}

static double acceleration(const Model *m, double x, double v) {
    return (m->r[VR_u] - m->r[VR_c] * v - m->r[VR_k] * x) / m->r[VR_m];
}

int model_step(Model *m, double h) {
    long n = substep_count(h, m->r[VR_internal_step]);
    if (n > LIMIT_STEPS)
        return model_fail(m, "a step of %g s needs %ld substeps of internal_step = %g s (limit %ld)",
                          h, n, m->r[VR_internal_step], LIMIT_STEPS);
    double dt = h / (double)n, x = m->s.x, v = m->s.v;
    for (long k = 0; k < n; k++) {
        double k1x = v, k1v = acceleration(m, x, v);
        double k2x = v + 0.5 * dt * k1v, k2v = acceleration(m, x + 0.5 * dt * k1x, k2x);
        double k3x = v + 0.5 * dt * k2v, k3v = acceleration(m, x + 0.5 * dt * k2x, k3x);
        double k4x = v + dt * k3v, k4v = acceleration(m, x + dt * k3x, k4x);
        x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    m->s.x = x;
    m->s.v = v;
    return 0;
}
