/* Test fixture: a physically usable contact plugin (ABI v2) that misbehaves
 * on demand, for the FMU tests (tests/test_plugin.py) and tests/plugin.rs.
 *
 * "faulty-coulomb": regularised Coulomb friction on a spring-damper,
 *   Fn = max(0, k*depth + d*rate) (penetration) or load (imposed load),
 *   Fx = mu*Fn*tanh((r*omega - v_x)/v_reg), Fy = -mu*Fn*tanh(v_y/v_reg),
 *   resistance_torque = Fx*r (the header's torque rule), v_reg = 1 cm/s.
 * Parameters:
 *   0 stiffness   N/m    2e5  [1, 1e9]
 *   1 damping     N.s/m  2e3  [0, 1e7]
 *   2 friction    1      0.5  [0, 10]
 *   3 fault       1      0    [0, 4]  0 none; 1 NaN longitudinal force;
 *                                     2 negative normal force; 3 BREAKS THE
 *                                     TORQUE RULE (resistance_torque = 0);
 *                                     4 evaluate fails with status 1
 *   4 fault_speed m/s    0    [0, 100] the fault acts only while
 *                                     |r*omega| >= fault_speed
 */
#include "rover_contact.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define V_REG 1.0e-2

static const rc_parameter_info PARAMETERS[5] = {
    {"stiffness", "N/m", "normal spring stiffness", 2.0e5, 1.0, 1.0e9},
    {"damping", "N.s/m", "normal damping", 2.0e3, 0.0, 1.0e7},
    {"friction", "1", "Coulomb friction coefficient", 0.5, 0.0, 10.0},
    {"fault", "1",
     "0 none, 1 NaN Fx, 2 negative Fn, 3 torque rule broken, 4 status 1",
     0.0, 0.0, 4.0},
    {"fault_speed", "m/s", "the fault acts while |r*omega| >= this", 0.0, 0.0,
     100.0},
};

typedef struct { double k, d, mu, fault_speed; int fault; } faulty;

RC_EXPORT uint32_t rover_contact_abi_version(void) {
    return ROVER_CONTACT_ABI_VERSION;
}
RC_EXPORT const char* rover_contact_name(void) { return "faulty-coulomb"; }
RC_EXPORT uint32_t rover_contact_parameter_count(void) { return 5u; }

RC_EXPORT int32_t rover_contact_parameter_info(uint32_t index,
                                               rc_parameter_info* info) {
    if (index >= 5u) return RC_ERROR;
    *info = PARAMETERS[index];
    return RC_OK;
}

RC_EXPORT void* rover_contact_create(const double* p, size_t n, char* err,
                                     size_t err_len) {
    faulty* f;
    if (n != 5u || p[3] != floor(p[3])) {
        if (err && err_len) snprintf(err, err_len, "faulty-coulomb: fault must be 0, 1, 2, 3 or 4");
        return NULL;
    }
    f = malloc(sizeof *f);
    if (!f) return NULL;
    f->k = p[0];
    f->d = p[1];
    f->mu = p[2];
    f->fault = (int)p[3];
    f->fault_speed = p[4];
    return f;
}

RC_EXPORT int32_t rover_contact_evaluate(void* handle, const rc_input* in,
                                         rc_output* out, char* err,
                                         size_t err_len) {
    const faulty* f = handle;
    double fn, r_omega = in->radius * in->omega, fx;
    int fault = fabs(r_omega) >= f->fault_speed ? f->fault : 0;
    if (in->support_mode == RC_SUPPORT_LOAD) {
        fn = in->load;
    } else {
        fn = in->depth > 0.0 ? f->k * in->depth + f->d * in->rate : 0.0;
        if (fn < 0.0) fn = 0.0;
    }
    if (fault == 4) {
        if (err && err_len) snprintf(err, err_len, "fault 4 requested at r*omega = %g m/s", r_omega);
        return RC_ERROR;
    }
    fx = f->mu * fn * tanh((r_omega - in->v_x) / V_REG);
    out->normal_force = fault == 2 ? -1.0 - fn : fn;
    out->longitudinal_force = fault == 1 ? NAN : fx;
    out->lateral_force = -f->mu * fn * tanh(in->v_y / V_REG);
    out->resistance_torque = fault == 3 ? 0.0 : fx * in->radius;
    out->sinkage = 0.0;
    out->entry_angle = 0.0;
    out->exit_angle = 0.0;
    return RC_OK;
}

RC_EXPORT void rover_contact_destroy(void* handle) { free(handle); }
