/* The SGP plant: M(X) acc + C(X, twist) twist + G(X) = J^T f + f_ext (paper eqs. (1)-(4)),
 * with the closed-form cylinder + piston leg terms of Taghirad ch. 5 (the formulas of
 * spinexo.model.kernels, written independently), integrated by classical RK4 on the state
 * [X, twist] with X_dot = [v, E(X)^-1 w] (paper eq. (6)).
 *
 * Per leg (facts.md section 2), with L = x + R b - a, l = |L|, s = L / l, v_B = v + w x R b:
 *   M_i = m2 s s^T + (I_xx / l^2 + m_c) (I - s s^T),
 *   C_i v_B = (2 / l) m_co l_dot v_perp + (m2 c_p2 / l^2) |v_perp|^2 s,
 *   G_i = -m_g g_perp - m2 (s . g) s,
 * mapped to the platform by J_i = [I, -[R b x]]: M += J_i^T M_i J_i and
 * C twist + G += J_i^T (M_i (w x (w x R b)) + C_i v_B + G_i).
 *
 * Actuators (f along each leg, J^T f on the platform): ideal f = duty max_force; or the DC motor
 * of spinexo.fmus.actuators, whose rotor inertia m_r = J_m g^2 (g = 2 pi N / lead) adds
 * J^T m_r (J acc + kappa) to the left side, kappa_i = s . (w x (w x R b)) + |v_perp|^2 / l being
 * the leg acceleration at zero platform acceleration. End-stops push back beyond either end.
 */
#include <math.h>

#include "model_api.h"
#include "rigid.h"
#include "substeps.h"

#define N_LEGS 6
#define LIMIT_STEPS 1000000L
#define PI 3.14159265358979323846

#define R_(name) (m->r[VR_##name])
#define LEG(name, i) (m->r[VR_##name + (i)])
#define JOINT(name, i, k) (m->r[VR_##name + 3 * (i) + (k)])

typedef struct {
    double length[N_LEGS], rate[N_LEGS];
    double s[N_LEGS][3], rb[N_LEGS][3], v_b[N_LEGS][3];
} Legs;

static void leg_kinematics(const Model *m, const double *y, Legs *legs) {
    double R[3][3];
    rotation_matrix(y[3], y[4], y[5], R);
    for (int i = 0; i < N_LEGS; i++) {
        double b[3] = {JOINT(platform_joint, i, 0), JOINT(platform_joint, i, 1),
                       JOINT(platform_joint, i, 2)};
        double w_rb[3];
        rotate(R, b, legs->rb[i]);
        double L[3];
        for (int k = 0; k < 3; k++) L[k] = y[k] + legs->rb[i][k] - JOINT(base_joint, i, k);
        double l = sqrt(dot(L, L));
        legs->length[i] = l;
        for (int k = 0; k < 3; k++) legs->s[i][k] = L[k] / l;
        cross(y + 9, legs->rb[i], w_rb);
        for (int k = 0; k < 3; k++) legs->v_b[i][k] = y[6 + k] + w_rb[k];
        legs->rate[i] = dot(legs->s[i], legs->v_b[i]);
    }
}

static double transmission(const Model *m, int i) {
    return 2.0 * PI * LEG(gear_ratio, i) / LEG(screw_lead, i);   /* motor rad per leg metre */
}

static double clip_duty(double duty) { return duty > 1.0 ? 1.0 : (duty < -1.0 ? -1.0 : duty); }

/* The actuator's force along leg i (N), end-stop included, rotor inertia excluded. */
static double leg_force(const Model *m, int i, double length, double rate) {
    double duty = clip_duty(LEG(duty, i)), force;
    if (I(VR_actuator_model) == 0) {
        force = duty * LEG(max_force, i);
    } else {
        double g = transmission(m, i), k = LEG(motor_constant, i);
        double current = (R_(supply_voltage) * duty - k * g * rate) / LEG(motor_resistance, i);
        force = LEG(efficiency, i) * g * k * current
                - LEG(coulomb_friction, i) * tanh(rate / R_(friction_velocity))
                - LEG(viscous_friction, i) * rate;
    }
    double lo = LEG(retracted_length, i), hi = lo + LEG(stroke, i), stop = 0.0;
    if (length > hi) {
        stop = -R_(end_stop_stiffness) * (length - hi) - R_(end_stop_damping) * rate;
        if (stop > 0.0) stop = 0.0;        /* an end-stop pushes back, never pulls */
    } else if (length < lo) {
        stop = R_(end_stop_stiffness) * (lo - length) - R_(end_stop_damping) * rate;
        if (stop < 0.0) stop = 0.0;
    }
    return force + stop;
}

/* Add J_i^T u (a force u at the joint) to the 6-vector out: [u; R b x u]. */
static void add_joint_force(const double rb[3], const double u[3], double out[6]) {
    double moment[3];
    cross(rb, u, moment);
    for (int k = 0; k < 3; k++) {
        out[k] += u[k];
        out[3 + k] += moment[k];
    }
}

/* d/dt [X, twist]; returns -1 if the mass matrix is not positive definite. */
static int derivative(const Model *m, const double *y, double *dy) {
    Legs legs;
    double M[36] = {0}, rhs[6];
    const double *w = y + 9, *g = &R_(gravity);
    const double m1 = R_(cylinder_mass), m2 = R_(piston_mass), i_xx = R_(limb_inertia);
    const int motor = I(VR_actuator_model) == 1;
    leg_kinematics(m, y, &legs);
    for (int k = 0; k < 6; k++) rhs[k] = m->r[VR_f_ext + k];
    /* platform: M_p = blkdiag(m_p I, R I_p R^T), C_p twist = [0; w x (R I_p R^T) w], G_p = [-m_p g; 0] */
    double R[3][3], I_base[3][3], Iw[3], gyro[3];
    rotation_matrix(y[3], y[4], y[5], R);
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            I_base[a][b] = 0.0;
            for (int k = 0; k < 3; k++) I_base[a][b] += R[a][k] * (&R_(platform_inertia))[k] * R[b][k];
        }
    for (int a = 0; a < 3; a++) {
        M[a * 6 + a] = R_(platform_mass);
        for (int b = 0; b < 3; b++) M[(3 + a) * 6 + 3 + b] = I_base[a][b];
        rhs[a] += R_(platform_mass) * g[a];
    }
    rotate((const double(*)[3])I_base, w, Iw);
    cross(w, Iw, gyro);
    for (int a = 0; a < 3; a++) rhs[3 + a] -= gyro[a];

    for (int i = 0; i < N_LEGS; i++) {
        const double *s = legs.s[i], *rb = legs.rb[i], *v_b = legs.v_b[i];
        const double l = legs.length[i], l_dot = legs.rate[i];
        const double c1 = LEG(cylinder_com, i), c_p2 = LEG(piston_com, i), c2 = l - c_p2;
        const double m_c = (m1 * c1 * c1 + m2 * c2 * c2) / (l * l);
        const double m_g = (m1 * c1 + m2 * c2) / l;
        const double m_co = m2 * c2 / l - i_xx / (l * l) - m_c;
        const double trans = i_xx / (l * l) + m_c;   /* M_i = m2 s s^T + trans (I - s s^T) */
        double Mi[3][3];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                Mi[a][b] = (m2 - trans) * s[a] * s[b] + (a == b ? trans : 0.0);
        /* J_i = [I, -[rb x]]; column c of M_i J_i, then J_i^T of it. */
        for (int c = 0; c < 6; c++) {
            double e[3] = {0.0, 0.0, 0.0}, col[3] = {0.0, 0.0, 0.0}, Jc[3], moment[3];
            if (c < 3) {
                Jc[0] = Jc[1] = Jc[2] = 0.0;
                Jc[c] = 1.0;
            } else {
                e[c - 3] = 1.0;
                cross(e, rb, Jc);            /* -[rb x] e = e x rb */
            }
            for (int a = 0; a < 3; a++) col[a] = Mi[a][0] * Jc[0] + Mi[a][1] * Jc[1] + Mi[a][2] * Jc[2];
            cross(rb, col, moment);
            for (int a = 0; a < 3; a++) {
                M[a * 6 + c] += col[a];
                M[(3 + a) * 6 + c] += moment[a];
            }
        }
        double w_rb[3], centripetal[3], v_perp[3], g_perp[3], h[3];
        cross(w, rb, w_rb);
        cross(w, w_rb, centripetal);                  /* J_i_dot twist = w x (w x R b) */
        const double s_g = dot(s, g);
        for (int a = 0; a < 3; a++) {
            v_perp[a] = v_b[a] - l_dot * s[a];
            g_perp[a] = g[a] - s_g * s[a];
        }
        const double vp2 = dot(v_perp, v_perp);
        for (int a = 0; a < 3; a++) {
            h[a] = Mi[a][0] * centripetal[0] + Mi[a][1] * centripetal[1] + Mi[a][2] * centripetal[2]
                   + (2.0 / l) * m_co * l_dot * v_perp[a] + (m2 * c_p2 / (l * l)) * vp2 * s[a]
                   - m_g * g_perp[a] - m2 * s_g * s[a];
            h[a] = -h[a];                              /* moved to the right-hand side */
        }
        add_joint_force(rb, h, rhs);
        double f = leg_force(m, i, l, l_dot), along[3];
        if (motor) {
            /* reflected rotor inertia: m_r (J_row acc + kappa) on the left */
            const double gt = transmission(m, i), m_r = LEG(rotor_inertia, i) * gt * gt;
            const double kappa = dot(s, centripetal) + vp2 / l;
            double row[6];
            cross(rb, s, row + 3);
            for (int a = 0; a < 3; a++) row[a] = s[a];
            for (int a = 0; a < 6; a++)
                for (int b = 0; b < 6; b++) M[a * 6 + b] += m_r * row[a] * row[b];
            f -= m_r * kappa;
        }
        for (int a = 0; a < 3; a++) along[a] = f * s[a];
        add_joint_force(rb, along, rhs);
    }
    if (cholesky_solve(6, M, rhs)) return -1;
    for (int k = 0; k < 3; k++) dy[k] = y[6 + k];
    euler_rates(y[4], y[5], w, dy + 3);
    for (int k = 0; k < 6; k++) dy[6 + k] = rhs[k];
    return 0;
}

int model_check(Model *m) {
    static const char *positive[] = {"platform_mass", "internal_step"};
    const double positive_values[] = {R_(platform_mass), R_(internal_step)};
    for (int k = 0; k < 2; k++)
        if (!(positive_values[k] > 0.0))
            return model_fail(m, "parameter %s = %g must be positive", positive[k], positive_values[k]);
    for (int k = 0; k < 3; k++)
        if (!((&R_(platform_inertia))[k] > 0.0))
            return model_fail(m, "parameter platform_inertia[%d] = %g must be positive", k + 1,
                              (&R_(platform_inertia))[k]);
    for (int i = 0; i < N_LEGS; i++) {
        if (!(LEG(retracted_length, i) > 0.0))
            return model_fail(m, "parameter retracted_length[%d] = %g must be positive", i + 1,
                              LEG(retracted_length, i));
        if (!(LEG(stroke, i) > 0.0))
            return model_fail(m, "parameter stroke[%d] = %g must be positive", i + 1, LEG(stroke, i));
        if (!(LEG(cylinder_com, i) < LEG(retracted_length, i)))
            return model_fail(m, "parameter cylinder_com[%d] = %g lies beyond the retracted length",
                              i + 1, LEG(cylinder_com, i));
        if (!(LEG(piston_com, i) < LEG(retracted_length, i)))
            return model_fail(m, "parameter piston_com[%d] = %g lies beyond the retracted length",
                              i + 1, LEG(piston_com, i));
    }
    if (I(VR_actuator_model) == 1) {
        static const int strict[] = {VR_motor_resistance, VR_motor_constant, VR_gear_ratio,
                                     VR_screw_lead, VR_efficiency};
        static const char *names[] = {"motor_resistance", "motor_constant", "gear_ratio",
                                      "screw_lead", "efficiency"};
        for (int k = 0; k < 5; k++)
            for (int i = 0; i < N_LEGS; i++)
                if (!(m->r[strict[k] + i] > 0.0))
                    return model_fail(m, "parameter %s[%d] = %g must be positive (actuator_model = 1)",
                                      names[k], i + 1, m->r[strict[k] + i]);
        if (!(R_(friction_velocity) > 0.0))
            return model_fail(m, "parameter friction_velocity = %g must be positive",
                              R_(friction_velocity));
    }
    Legs legs;
    double y[12];
    for (int k = 0; k < 6; k++) {
        y[k] = m->r[VR_x0 + k];
        y[6 + k] = m->r[VR_v0 + k];
    }
    if (!(fabs(y[4]) < 0.5 * PI))
        return model_fail(m, "parameter x0[5] (beta) = %g rad is at or beyond the Euler singularity",
                          y[4]);
    leg_kinematics(m, y, &legs);
    for (int i = 0; i < N_LEGS; i++) {
        double lo = LEG(retracted_length, i), hi = lo + LEG(stroke, i);
        if (!(legs.length[i] >= lo && legs.length[i] <= hi))
            return model_fail(m, "parameter x0 puts leg %d at %.6g m, outside its stroke [%.6g, %.6g] m",
                              i + 1, legs.length[i], lo, hi);
    }
    return 0;
}

int model_start(Model *m) {
    for (int k = 0; k < 6; k++) {
        m->s.y[k] = m->r[VR_x0 + k];
        m->s.y[6 + k] = m->r[VR_v0 + k];
    }
    return 0;
}

void model_outputs(Model *m) {
    Legs legs;
    leg_kinematics(m, m->s.y, &legs);
    for (int i = 0; i < N_LEGS; i++) {
        m->r[VR_q + i] = legs.length[i];
        m->r[VR_q_dot + i] = legs.rate[i];
        m->r[VR_f_act + i] = leg_force(m, i, legs.length[i], legs.rate[i]);
    }
    for (int k = 0; k < 6; k++) {
        m->r[VR_x + k] = m->s.y[k];
        m->r[VR_v + k] = m->s.y[6 + k];
    }
}

int model_step(Model *m, double h) {
    long n = substep_count(h, R_(internal_step));
    if (n > LIMIT_STEPS)
        return model_fail(m, "a step of %g s needs %ld substeps of internal_step = %g s (limit %ld)",
                          h, n, R_(internal_step), LIMIT_STEPS);
    double dt = h / (double)n, *y = m->s.y;
    double k1[12], k2[12], k3[12], k4[12], tmp[12];
    for (long step = 0; step < n; step++) {
        int bad = derivative(m, y, k1);
        for (int k = 0; k < 12; k++) tmp[k] = y[k] + 0.5 * dt * k1[k];
        bad |= derivative(m, tmp, k2);
        for (int k = 0; k < 12; k++) tmp[k] = y[k] + 0.5 * dt * k2[k];
        bad |= derivative(m, tmp, k3);
        for (int k = 0; k < 12; k++) tmp[k] = y[k] + dt * k3[k];
        bad |= derivative(m, tmp, k4);
        if (bad)
            return model_fail(m, "the mass matrix is not positive definite at t = %g s (pose out of "
                              "the workspace, or non-finite state)", m->time + step * dt);
        for (int k = 0; k < 12; k++) y[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
    }
    return 0;
}
