/* The platform's environment: a contact wrench on the platform and the six pad normal forces.
 *
 * environment 0 (paper, collision simulation): a half-space obstacle whose face passes through
 *   obstacle_point with outward normal n_o. The platform origin's penetration d = (o - x) . n_o
 *   gives F = max(0, K_o d + C_o d_dot) n_o at the platform origin (no moment) while d > 0. The
 *   pads are told the same force: it is split over the two pads whose push directions -n_j
 *   bracket F in the xy-plane, so the pads' forces sum to F's horizontal part.
 * environments 1 and 2: the body touches each pad j; its surface is the plane through the pad at
 *   the reference pose, moved in by the preload, normal n_j (base frame, at the reference pose).
 *   Penetration d_j = preload + (P_j - P_j_ref - r) . n_j with P_j = x + R p_j and r the body's
 *   displacement; the pad force f_j >= 0 acts along the pad's own normal, on the platform as
 *   -f_j R n_j at P_j (so the wrench is exactly what ideal pad sensors report).
 *   1: wooden rig, a rigid body (mass, springs and dampers to ground per axis, state r, r_dot)
 *      with Hunt-Crossley foam f_j = k d^n (1 + lambda d_dot), starting at its equilibrium;
 *   2: torso segment fixed to the base, tissue f_j = k_j d_j + c_j d_dot_j with
 *      k_j = sum_k n_jk^2 K_k (stiffness per base direction), likewise c_j.
 */
#include <math.h>

#include "model_api.h"
#include "rigid.h"
#include "substeps.h"

#define N_PADS 6
#define LIMIT_STEPS 1000000L
#define R_(name) (m->r[VR_##name])
#define ROW(name, j, k) (m->r[VR_##name + 3 * (j) + (k)])

typedef struct {
    double force[N_PADS], depth[N_PADS];
    double wrench[6];
    double on_rig[3];       /* total pad force on the rig's body */
    double obstacle_depth;
} Contact;

static void unit_normal(const Model *m, int j, double n[3]) {
    double len = sqrt(ROW(pad_normal, j, 0) * ROW(pad_normal, j, 0) +
                      ROW(pad_normal, j, 1) * ROW(pad_normal, j, 1) +
                      ROW(pad_normal, j, 2) * ROW(pad_normal, j, 2));
    for (int k = 0; k < 3; k++) n[k] = ROW(pad_normal, j, k) / len;
}

/* Split a horizontal force F over the two pads whose push directions -n_j bracket it. */
static void split_over_pads(const Model *m, const double R[3][3], const double F[3], double *force) {
    double d[N_PADS][2], best = INFINITY;
    int best_j = -1, best_k = -1;
    double best_a = 0.0, best_b = 0.0;
    for (int j = 0; j < N_PADS; j++) {
        double n[3], nw[3];
        unit_normal(m, j, n);
        rotate(R, n, nw);
        d[j][0] = -nw[0];
        d[j][1] = -nw[1];
        force[j] = 0.0;
    }
    for (int j = 0; j < N_PADS; j++)
        for (int k = j + 1; k < N_PADS; k++) {
            double det = d[j][0] * d[k][1] - d[k][0] * d[j][1];
            if (fabs(det) < 1e-9) continue;
            double a = (F[0] * d[k][1] - d[k][0] * F[1]) / det;
            double b = (d[j][0] * F[1] - F[0] * d[j][1]) / det;
            if (a >= 0.0 && b >= 0.0 && a + b < best) {
                best = a + b; best_j = j; best_k = k; best_a = a; best_b = b;
            }
        }
    if (best_j >= 0) {
        force[best_j] = best_a;
        force[best_k] = best_b;
    }
}

static void obstacle(const Model *m, Contact *c) {
    double n[3], len, R[3][3], F[3];
    len = sqrt(dot(&R_(obstacle_normal), &R_(obstacle_normal)));
    for (int k = 0; k < 3; k++) n[k] = (&R_(obstacle_normal))[k] / len;
    double depth = 0.0, rate = 0.0;
    for (int k = 0; k < 3; k++) {
        depth += ((&R_(obstacle_point))[k] - m->r[VR_x + k]) * n[k];
        rate -= m->r[VR_v + k] * n[k];
    }
    double f = depth > 0.0 ? R_(obstacle_stiffness) * depth + R_(obstacle_damping) * rate : 0.0;
    if (f < 0.0) f = 0.0;                        /* an obstacle pushes, never pulls */
    c->obstacle_depth = depth;
    for (int k = 0; k < 3; k++) {
        F[k] = f * n[k];
        c->wrench[k] = F[k];
        c->wrench[3 + k] = 0.0;
    }
    rotation_matrix(m->r[VR_x + 3], m->r[VR_x + 4], m->r[VR_x + 5], R);
    split_over_pads(m, R, F, c->force);
    for (int j = 0; j < N_PADS; j++) c->depth[j] = 0.0;
}

/* Environments 1 and 2: what depends on the platform only (constant over a doStep). */
typedef struct {
    double n[N_PADS][3];       /* body surface normal at pad j (base frame): penetration */
    double push[N_PADS][3];    /* the pad's own normal R n_j: direction of the pad force */
    double rp[N_PADS][3];      /* R p_j */
    double depth[N_PADS];      /* penetration with the rig's body at rest at r = 0 */
    double rate[N_PADS];       /* penetration rate with the body at rest */
    double k[N_PADS], c[N_PADS];   /* tissue stiffness and damping of pad j */
} PadGeometry;

static void pad_geometry(const Model *m, PadGeometry *g) {
    const int foam = m->i[VR_environment - VR_INTEGER_OFFSET] == 1;
    double R[3][3], R_ref[3][3];
    const double *x = &m->r[VR_x], *v = &m->r[VR_v], *ref = &R_(reference_pose);
    rotation_matrix(x[3], x[4], x[5], R);
    rotation_matrix(ref[3], ref[4], ref[5], R_ref);
    for (int j = 0; j < N_PADS; j++) {
        double p[3] = {ROW(pad_position, j, 0), ROW(pad_position, j, 1), ROW(pad_position, j, 2)};
        double np[3], rp_ref[3], w_rp[3], *n = g->n[j], *rp = g->rp[j];
        unit_normal(m, j, np);
        rotate(R_ref, np, n);
        rotate(R, np, g->push[j]);
        rotate(R, p, rp);
        rotate(R_ref, p, rp_ref);
        cross(v + 3, rp, w_rp);
        g->depth[j] = foam ? R_(foam_preload) : R_(tissue_preload);
        g->rate[j] = 0.0;
        g->k[j] = g->c[j] = 0.0;
        for (int k = 0; k < 3; k++) {
            g->depth[j] += (x[k] + rp[k] - ref[k] - rp_ref[k]) * n[k];
            g->rate[j] += (v[k] + w_rp[k]) * n[k];
            g->k[j] += n[k] * n[k] * (&R_(tissue_stiffness))[k];
            g->c[j] += n[k] * n[k] * (&R_(tissue_damping))[k];
        }
    }
}

/* Pad forces with the rig's body at displacement r moving at r_dot (zero for environment 2). */
static void pads(const Model *m, const PadGeometry *g, const double *rig, Contact *c) {
    const int foam = m->i[VR_environment - VR_INTEGER_OFFSET] == 1;
    for (int k = 0; k < 6; k++) c->wrench[k] = 0.0;
    for (int k = 0; k < 3; k++) c->on_rig[k] = 0.0;
    c->obstacle_depth = 0.0;
    for (int j = 0; j < N_PADS; j++) {
        const double *n = g->n[j];
        double depth = g->depth[j] - dot(rig, n), rate = g->rate[j] - dot(rig + 3, n), f = 0.0;
        if (depth > 0.0) {
            if (foam)
                f = R_(foam_stiffness) * pow(depth, R_(foam_exponent)) * (1.0 + R_(foam_damping) * rate);
            else
                f = g->k[j] * depth + g->c[j] * rate;
            if (f < 0.0) f = 0.0;
        }
        c->force[j] = f;
        c->depth[j] = depth;
        double push[3], moment[3];
        for (int k = 0; k < 3; k++) {
            push[k] = -f * g->push[j][k];
            c->on_rig[k] += f * g->push[j][k];
        }
        cross(g->rp[j], push, moment);
        for (int k = 0; k < 3; k++) {
            c->wrench[k] += push[k];
            c->wrench[3 + k] += moment[k];
        }
    }
}

static void contact(const Model *m, const double *rig, Contact *c) {
    static const double no_rig[6] = {0, 0, 0, 0, 0, 0};
    int environment = m->i[VR_environment - VR_INTEGER_OFFSET];
    PadGeometry g;
    if (environment == 0) {
        obstacle(m, c);
        return;
    }
    pad_geometry(m, &g);
    pads(m, &g, environment == 1 ? rig : no_rig, c);
}

static void rig_derivative(const Model *m, const PadGeometry *g, const double *rig, double *d) {
    Contact c;
    pads(m, g, rig, &c);
    for (int k = 0; k < 3; k++) {
        d[k] = rig[3 + k];
        d[3 + k] = (c.on_rig[k] - R_(rig_stiffness) * rig[k] - R_(rig_damping) * rig[3 + k])
                   / R_(rig_mass);
    }
}

int model_check(Model *m) {
    for (int j = 0; j < N_PADS; j++) {
        double n[3] = {ROW(pad_normal, j, 0), ROW(pad_normal, j, 1), ROW(pad_normal, j, 2)};
        if (!(dot(n, n) > 1e-24))
            return model_fail(m, "parameter pad_normal[%d,*] must not be zero", j + 1);
    }
    if (!(dot(&R_(obstacle_normal), &R_(obstacle_normal)) > 1e-24))
        return model_fail(m, "parameter obstacle_normal must not be zero");
    if (!(R_(rig_mass) > 0.0)) return model_fail(m, "parameter rig_mass = %g must be positive", R_(rig_mass));
    if (!(R_(internal_step) > 0.0))
        return model_fail(m, "parameter internal_step = %g must be positive", R_(internal_step));
    return 0;
}

/* The rig's body starts at rest where its springs balance the preloaded foam (Newton). */
int model_start(Model *m) {
    double *rig = m->s.rig;
    for (int k = 0; k < 6; k++) rig[k] = 0.0;
    if (m->i[VR_environment - VR_INTEGER_OFFSET] != 1) return 0;
    double saved[12];
    for (int k = 0; k < 6; k++) {      /* settle against the platform at the reference pose */
        saved[k] = m->r[VR_x + k];
        saved[6 + k] = m->r[VR_v + k];
        m->r[VR_x + k] = (&R_(reference_pose))[k];
        m->r[VR_v + k] = 0.0;
    }
    PadGeometry g;
    pad_geometry(m, &g);
    for (int iteration = 0; iteration < 50; iteration++) {
        double residual[6], J[9], step[3], shifted[6], r2[6];
        rig_derivative(m, &g, rig, residual);
        double size = fabs(residual[3]) + fabs(residual[4]) + fabs(residual[5]);
        if (size < 1e-12) break;
        for (int col = 0; col < 3; col++) {
            for (int k = 0; k < 6; k++) shifted[k] = rig[k];
            shifted[col] += 1e-7;
            rig_derivative(m, &g, shifted, r2);
            for (int row = 0; row < 3; row++) J[row * 3 + col] = -(r2[3 + row] - residual[3 + row]) / 1e-7;
        }
        for (int k = 0; k < 3; k++) step[k] = residual[3 + k];
        /* -J is the (symmetric, positive) stiffness over mass; solve J step = residual */
        if (cholesky_solve(3, J, step)) break;
        for (int k = 0; k < 3; k++) rig[k] += step[k];
    }
    for (int k = 0; k < 6; k++) {
        m->r[VR_x + k] = saved[k];
        m->r[VR_v + k] = saved[6 + k];
    }
    return 0;
}

void model_outputs(Model *m) {
    Contact c;
    contact(m, m->s.rig, &c);
    for (int k = 0; k < 6; k++) m->r[VR_f_ext + k] = c.wrench[k];
    for (int j = 0; j < N_PADS; j++) {
        m->r[VR_f_pad + j] = c.force[j];
        m->r[VR_penetration + j] = c.depth[j];
        m->r[VR_contact + j] = c.force[j] > 0.0 ? 1.0 : 0.0;
    }
    R_(obstacle_penetration) = c.obstacle_depth;
}

int model_step(Model *m, double h) {
    if (m->i[VR_environment - VR_INTEGER_OFFSET] != 1) return 0;   /* no state */
    long n = substep_count(h, R_(internal_step));
    if (n > LIMIT_STEPS)
        return model_fail(m, "a step of %g s needs %ld substeps of internal_step = %g s (limit %ld)",
                          h, n, R_(internal_step), LIMIT_STEPS);
    double dt = h / (double)n, *y = m->s.rig, k1[6], k2[6], k3[6], k4[6], tmp[6];
    PadGeometry g;
    pad_geometry(m, &g);              /* the inputs are held over the step */
    for (long step = 0; step < n; step++) {
        rig_derivative(m, &g, y, k1);
        for (int k = 0; k < 6; k++) tmp[k] = y[k] + 0.5 * dt * k1[k];
        rig_derivative(m, &g, tmp, k2);
        for (int k = 0; k < 6; k++) tmp[k] = y[k] + 0.5 * dt * k2[k];
        rig_derivative(m, &g, tmp, k3);
        for (int k = 0; k < 6; k++) tmp[k] = y[k] + dt * k3[k];
        rig_derivative(m, &g, tmp, k4);
        for (int k = 0; k < 6; k++) y[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
    }
    if (!(isfinite(y[0]) && isfinite(y[1]) && isfinite(y[2])))
        return model_fail(m, "the test rig's body left all bounds at t = %g s", m->time);
    return 0;
}
