/* Leg potentiometers and FSR 402 pad sensors through the ADC.
 *
 * Potentiometer: V = (1 + gain error) pot_supply (q - retracted_length) / stroke + offset
 *   + noise; ADC; q_meas = retracted_length + stroke V_adc / pot_supply (nominal calibration).
 * FSR: the sensor feels F_h = hysteresis(g F) with g its part gain; R = R_sat + R_1N F_h^-p,
 *   capped at R_open; V = supply R_m / (R_m + R) + noise; ADC; back to newtons by inverting the
 *   nominal curve (g = 1, no hysteresis), clipped to [0, fsr_max_force].
 * Hysteresis (play operator): the remembered force y stays within [F, (1 + h) F], so the sensor
 *   follows a rising load and reads up to h high while unloading.
 * ADC: code = round((V + range) / lsb) clipped to [0, 2^bits - 1], lsb = 2 range / 2^bits,
 *   V_adc = code lsb - range.
 * Random draws (splitmix64 + Box-Muller) come from the seed: the part-to-part errors at
 * initialisation, then one noise sample per channel per doStep, held for the step's outputs.
 */
#include <math.h>
#include <stdint.h>

#include "model_api.h"

#define N_CHANNELS 6
#define R_(name) (m->r[VR_##name])
#define LEG(name, i) (m->r[VR_##name + (i)])

static uint64_t next_random(uint64_t *state) {
    uint64_t z = (*state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *state) {        /* in (0, 1) */
    return ((double)(next_random(state) >> 11) + 0.5) / 9007199254740992.0;
}

static double gaussian(uint64_t *state) {
    double u1 = uniform(state), u2 = uniform(state);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

static double adc(const Model *m, double volts) {
    double levels = ldexp(1.0, I(VR_adc_bits)), range = R_(adc_range);
    double lsb = 2.0 * range / levels;
    double code = floor((volts + range) / lsb + 0.5);
    if (code < 0.0) code = 0.0;
    if (code > levels - 1.0) code = levels - 1.0;
    return code * lsb - range;
}

static double fsr_resistance(const Model *m, double force) {
    double open = R_(fsr_open_resistance);
    if (!(force > 0.0)) return open;
    double r = R_(fsr_saturation_resistance) + R_(fsr_resistance_1n) * pow(force, -R_(fsr_exponent));
    return r < open ? r : open;
}

/* The nominal calibration: the force that gives divider voltage V with g = 1, no hysteresis. */
static double fsr_force(const Model *m, double volts) {
    if (!(volts > 0.0)) return 0.0;
    double resistance = R_(fsr_divider_resistance) * (R_(fsr_supply) / volts - 1.0);
    if (resistance >= R_(fsr_open_resistance)) return 0.0;
    double excess = resistance - R_(fsr_saturation_resistance);
    if (!(excess > 0.0)) return R_(fsr_max_force);
    double force = pow(excess / R_(fsr_resistance_1n), -1.0 / R_(fsr_exponent));
    return force < R_(fsr_max_force) ? force : R_(fsr_max_force);
}

static double play(double memory, double force, double h) {
    double lo = force, hi = (1.0 + h) * force;
    return memory < lo ? lo : (memory > hi ? hi : memory);
}

int model_check(Model *m) {
    static const int strict[] = {VR_adc_range, VR_pot_supply, VR_fsr_supply, VR_fsr_divider_resistance,
                                 VR_fsr_resistance_1n, VR_fsr_exponent, VR_fsr_open_resistance};
    static const char *names[] = {"adc_range", "pot_supply", "fsr_supply", "fsr_divider_resistance",
                                  "fsr_resistance_1n", "fsr_exponent", "fsr_open_resistance"};
    for (int k = 0; k < 7; k++)
        if (!(m->r[strict[k]] > 0.0))
            return model_fail(m, "parameter %s = %g must be positive", names[k], m->r[strict[k]]);
    for (int i = 0; i < N_CHANNELS; i++)
        if (!(LEG(stroke, i) > 0.0))
            return model_fail(m, "parameter stroke[%d] = %g must be positive", i + 1, LEG(stroke, i));
    return 0;
}

static void draw_noise(Model *m) {
    int on = B(VR_noise);
    for (int i = 0; i < N_CHANNELS; i++) {
        double a = gaussian(&m->s.rng), b = gaussian(&m->s.rng);   /* drawn even when off */
        m->s.pot_noise[i] = on ? R_(pot_noise) * a : 0.0;
        m->s.fsr_noise[i] = on ? R_(fsr_noise) * b : 0.0;
    }
}

int model_start(Model *m) {
    m->s.rng = 0x5DEECE66DULL ^ (uint64_t)(uint32_t)I(VR_seed) * 0x9E3779B97F4A7C15ULL;
    for (int i = 0; i < N_CHANNELS; i++) {
        m->s.pot_offset[i] = R_(pot_offset_spread) * gaussian(&m->s.rng);
        m->s.pot_gain[i] = R_(pot_gain_spread) * gaussian(&m->s.rng);
        m->s.fsr_gain[i] = 1.0 + R_(fsr_gain_spread) * gaussian(&m->s.rng);
        if (m->s.fsr_gain[i] < 0.0) m->s.fsr_gain[i] = 0.0;
        m->s.fsr_memory[i] = 0.0;
    }
    draw_noise(m);
    return 0;
}

void model_outputs(Model *m) {
    for (int i = 0; i < N_CHANNELS; i++) {
        double fraction = (LEG(q, i) - LEG(retracted_length, i)) / LEG(stroke, i);
        double gain = 1.0 + LEG(pot_gain_error, i) + m->s.pot_gain[i];
        double volts = gain * R_(pot_supply) * fraction + LEG(pot_offset, i) + m->s.pot_offset[i]
                       + m->s.pot_noise[i];
        m->r[VR_q_meas + i] = LEG(retracted_length, i) + LEG(stroke, i) * adc(m, volts) / R_(pot_supply);

        double felt = play(m->s.fsr_memory[i], m->s.fsr_gain[i] * LEG(f_pad, i), R_(fsr_hysteresis));
        double r = fsr_resistance(m, felt), rm = R_(fsr_divider_resistance);
        double divider = R_(fsr_supply) * rm / (rm + r) + m->s.fsr_noise[i];
        m->r[VR_f_meas + i] = fsr_force(m, adc(m, divider));
    }
}

int model_step(Model *m, double h) {
    (void)h;
    for (int i = 0; i < N_CHANNELS; i++)
        m->s.fsr_memory[i] = play(m->s.fsr_memory[i], m->s.fsr_gain[i] * LEG(f_pad, i),
                                  R_(fsr_hysteresis));
    draw_noise(m);
    return 0;
}
