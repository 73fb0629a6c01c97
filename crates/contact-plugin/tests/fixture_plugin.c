/* Test fixture: a tiny C contact plugin built by tests/plugin.rs with cc.
 *
 * Default build: a valid ABI v2 plugin declaring two parameters
 *   0 "gain" [1]        default 0.5, range [0, 1]
 *   1 "offset" [N]      default 1,   range [-inf, inf]
 * whose outputs echo its inputs so the test can check the struct layouts
 * field by field:
 *   normal_force = load + 1000*depth + offset, longitudinal_force = omega,
 *   lateral_force = v_y, resistance_torque = 100*radius + gain,
 *   sinkage = width, entry_angle = v_x,
 *   exit_angle = rate + 10*support_mode + 100*reserved.
 * Macros make it a bad plugin:
 *   ABI=<n>          report ABI version n (e.g. 1: a version 1 plugin)
 *   OMIT_EVALUATE    do not export rover_contact_evaluate
 *   OMIT_INFO        do not export rover_contact_parameter_info
 *   CREATE_FAILS     create returns NULL with a message
 *   NEG_NORMAL       return a negative normal force
 *   DESTROY_LOG=".." append a line to that file in destroy
 *   COUNT=<n>        declare n parameters (more than 2 repeat "offset")
 *   BAD_DECL=<k>     declaration 1 is broken: 1 default outside the range,
 *                    2 NULL name, 3 name "gain" (repeated), 4 min > max,
 *                    5 parameter_info fails, 6 name with a space
 */
#include "rover_contact.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef ABI
#define ABI ROVER_CONTACT_ABI_VERSION
#endif
#ifndef COUNT
#define COUNT 2u
#endif
#ifndef BAD_DECL
#define BAD_DECL 0
#endif

typedef struct { double gain, offset; } fixture;

RC_EXPORT uint32_t rover_contact_abi_version(void) { return ABI; }

RC_EXPORT const char* rover_contact_name(void) { return "c-fixture"; }

RC_EXPORT uint32_t rover_contact_parameter_count(void) { return COUNT; }

#ifndef OMIT_INFO
RC_EXPORT int32_t rover_contact_parameter_info(uint32_t index,
                                               rc_parameter_info* info) {
    if (index >= COUNT) return RC_ERROR;
    if (index == 0) {
        info->name = "gain";
        info->unit = "1";
        info->description = "added to the resistance torque";
        info->default_value = 0.5;
        info->min = 0.0;
        info->max = 1.0;
        return RC_OK;
    }
    info->name = "offset";
    info->unit = "N";
    info->description = "added to the normal force";
    info->default_value = 1.0;
    info->min = -HUGE_VAL;
    info->max = HUGE_VAL;
    if (index == 1) {
        switch (BAD_DECL) {
        case 1: info->min = 2.0; info->max = 3.0; break;
        case 2: info->name = NULL; break;
        case 3: info->name = "gain"; break;
        case 4: info->min = 1.0; info->max = -1.0; break;
        case 5: return RC_ERROR;
        case 6: info->name = "two words"; break;
        default: break;
        }
    }
    return RC_OK;
}
#endif

RC_EXPORT void* rover_contact_create(const double* params, size_t n_params,
                                     char* err, size_t err_len) {
#ifdef CREATE_FAILS
    if (err && err_len > 0) {
        snprintf(err, err_len, "fixture refuses: gain = %g with offset = %g",
                 n_params > 0 ? params[0] : 0.0, n_params > 1 ? params[1] : 0.0);
    }
    return NULL;
#else
    fixture* f;
    if (n_params != COUNT) {
        if (err && err_len > 0) snprintf(err, err_len, "wrong count");
        return NULL;
    }
    f = malloc(sizeof *f);
    if (f) {
        f->gain = params[0];
        f->offset = params[1];
    }
    return f;
#endif
}

#ifndef OMIT_EVALUATE
RC_EXPORT int32_t rover_contact_evaluate(void* handle, const rc_input* in,
                                         rc_output* out, char* err,
                                         size_t err_len) {
    const fixture* f = handle;
    (void)err;
    (void)err_len;
    out->normal_force = in->load + 1000.0 * in->depth + f->offset;
#ifdef NEG_NORMAL
    out->normal_force = -5.0;
#endif
    out->longitudinal_force = in->omega;
    out->lateral_force = in->v_y;
    out->resistance_torque = 100.0 * in->radius + f->gain;
    out->sinkage = in->width;
    out->entry_angle = in->v_x;
    out->exit_angle = in->rate + 10.0 * in->support_mode + 100.0 * in->reserved;
    return RC_OK;
}
#endif

RC_EXPORT void rover_contact_destroy(void* handle) {
#ifdef DESTROY_LOG
    FILE* log = fopen(DESTROY_LOG, "a");
    if (log) {
        fputs(handle ? "destroy\n" : "destroy NULL\n", log);
        fclose(log);
    }
#endif
    free(handle);
}
