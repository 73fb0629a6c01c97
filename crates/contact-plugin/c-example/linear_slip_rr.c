/*
 * Example contact plugin in C (ABI version 2): "linear-slip-rr".
 *
 * The linear slip-stiffness law of the Rust example
 * (crates/contact-plugin-example) plus a rolling-resistance moment, written
 * from include/rover_contact.h alone. Build it with any C99 compiler:
 *
 *   cc -std=c99 -O2 -shared -fPIC -I../include linear_slip_rr.c -lm \
 *      -o libcontact_plugin_c_example.so
 *
 * (or `make` in this directory; the tests compile it the same way).
 *
 * Model (SI units, frames and signs of the header):
 *   Normal force   Fn = max(0, Kw*depth + Dw*rate) when depth > 0, else 0;
 *                  Fn = load under an imposed load (rigid ground, sinkage 0).
 *   Slip           sigma = (r*omega - v_x) / max(|r*omega|, |v_x|, 1 mm/s),
 *                  alpha = atan2(v_y, max(|v_x|, 1 mm/s)).
 *   Forces         Fx = Fn*clamp(C_sigma*sigma, -mu, mu),
 *                  Fy = -Fn*clamp(C_alpha*alpha, -mu, mu).
 *   Torque         resistance_torque = Fx*r + M_rr,
 *                  M_rr = c_rr*Fn*r*tanh(r*omega / 1 cm/s):
 *                  THE TORQUE RULE of the header (section 2). Fx*r is the
 *                  moment of the traction about the axle; M_rr has the sign
 *                  of omega, so M_rr*omega >= 0 and the contact only ever
 *                  dissipates: tau*omega = Fx*v_x + Fx*(r*omega - v_x)
 *                  + M_rr*omega >= Fx*v_x in steady state.
 *
 * Parameters (declared through rover_contact_parameter_info):
 *   0 normal_stiffness     Kw       N/m    2e5   [1, 1e9]
 *   1 normal_damping       Dw       N.s/m  2e3   [0, 1e7]
 *   2 slip_stiffness       C_sigma  1      5     [0, 1e3]
 *   3 cornering_stiffness  C_alpha  1/rad  5     [0, 1e3]
 *   4 friction             mu       1      0.6   [0, 10]
 *   5 rolling_resistance   c_rr     1      0.02  [0, 1]
 *
 * The instance is immutable after create, so evaluate is thread-safe; no
 * function performs I/O or can abort.
 */
#include "rover_contact.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define N_PARAMS 6u
#define SPEED_FLOOR 1.0e-3      /* m/s */
#define ROLLING_REG_SPEED 1.0e-2 /* m/s */

static const rc_parameter_info PARAMETERS[N_PARAMS] = {
    {"normal_stiffness", "N/m",
     "Normal spring stiffness Kw: Fn = Kw*depth + Dw*rate under penetration",
     2.0e5, 1.0, 1.0e9},
    {"normal_damping", "N.s/m", "Normal damping Dw", 2.0e3, 0.0, 1.0e7},
    {"slip_stiffness", "1",
     "Longitudinal slip stiffness C_sigma: Fx/Fn = clamp(C_sigma*sigma, -mu, mu)",
     5.0, 0.0, 1.0e3},
    {"cornering_stiffness", "1/rad",
     "Lateral slip stiffness C_alpha: -Fy/Fn = clamp(C_alpha*alpha, -mu, mu)",
     5.0, 0.0, 1.0e3},
    {"friction", "1", "Friction limit mu of both forces", 0.6, 0.0, 10.0},
    {"rolling_resistance", "1",
     "Rolling-resistance coefficient c_rr: moment c_rr*Fn*r opposing the spin",
     0.02, 0.0, 1.0},
};

typedef struct model {
    double stiffness, damping, slip_stiffness, cornering_stiffness, friction,
        rolling_resistance;
} model;

static void write_err(char* err, size_t err_len, const char* text) {
    if (err && err_len > 0) snprintf(err, err_len, "%s", text);
}

static double clamp(double x, double lo, double hi) {
    return x < lo ? lo : (x > hi ? hi : x);
}

static double max3(double a, double b, double c) {
    double m = a > b ? a : b;
    return m > c ? m : c;
}

RC_EXPORT uint32_t rover_contact_abi_version(void) {
    return ROVER_CONTACT_ABI_VERSION;
}

RC_EXPORT const char* rover_contact_name(void) { return "linear-slip-rr"; }

RC_EXPORT uint32_t rover_contact_parameter_count(void) { return N_PARAMS; }

RC_EXPORT int32_t rover_contact_parameter_info(uint32_t index,
                                               rc_parameter_info* info) {
    if (index >= N_PARAMS || !info) return RC_ERROR;
    *info = PARAMETERS[index];
    return RC_OK;
}

RC_EXPORT void* rover_contact_create(const double* params, size_t n_params,
                                     char* err, size_t err_len) {
    model* m;
    if (n_params != N_PARAMS || !params) {
        char text[96];
        snprintf(text, sizeof text,
                 "linear-slip-rr declares %u parameters, got %lu", N_PARAMS,
                 (unsigned long)n_params);
        write_err(err, err_len, text);
        return NULL;
    }
    /* The host has checked every value against its declared range. */
    m = malloc(sizeof *m);
    if (!m) {
        write_err(err, err_len, "linear-slip-rr: out of memory");
        return NULL;
    }
    m->stiffness = params[0];
    m->damping = params[1];
    m->slip_stiffness = params[2];
    m->cornering_stiffness = params[3];
    m->friction = params[4];
    m->rolling_resistance = params[5];
    return m;
}

RC_EXPORT int32_t rover_contact_evaluate(void* handle, const rc_input* in,
                                         rc_output* out, char* err,
                                         size_t err_len) {
    const model* m = handle;
    double fn, r_omega, sigma, alpha, fx, fy, rolling;
    if (!m || !in || !out) {
        write_err(err, err_len, "linear-slip-rr: NULL handle, input or output");
        return RC_ERROR;
    }
    switch (in->support_mode) {
    case RC_SUPPORT_PENETRATION:
        fn = in->depth > 0.0 ? m->stiffness * in->depth + m->damping * in->rate
                             : 0.0;
        if (fn < 0.0) fn = 0.0;
        break;
    case RC_SUPPORT_LOAD:
        fn = in->load;
        break;
    default: {
        char text[80];
        snprintf(text, sizeof text,
                 "linear-slip-rr: unknown support_mode %d (expected 0 or 1)",
                 (int)in->support_mode);
        write_err(err, err_len, text);
        return RC_ERROR;
    }
    }
    r_omega = in->radius * in->omega;
    sigma = (r_omega - in->v_x) / max3(fabs(r_omega), fabs(in->v_x), SPEED_FLOOR);
    alpha = atan2(in->v_y, fabs(in->v_x) > SPEED_FLOOR ? fabs(in->v_x) : SPEED_FLOOR);
    fx = fn * clamp(m->slip_stiffness * sigma, -m->friction, m->friction);
    fy = -fn * clamp(m->cornering_stiffness * alpha, -m->friction, m->friction);
    rolling = m->rolling_resistance * fn * in->radius *
              tanh(r_omega / ROLLING_REG_SPEED);
    out->normal_force = fn;
    out->longitudinal_force = fx;
    out->lateral_force = fy;
    out->resistance_torque = fx * in->radius + rolling; /* THE TORQUE RULE */
    out->sinkage = 0.0;
    out->entry_angle = 0.0;
    out->exit_angle = 0.0;
    return RC_OK;
}

RC_EXPORT void rover_contact_destroy(void* handle) { free(handle); }
