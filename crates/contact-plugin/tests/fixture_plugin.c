/* Test fixture: a tiny C contact plugin built by tests/plugin.rs with gcc.
 *
 * Default build: a valid plugin whose outputs echo its inputs so the test can
 * check the struct layouts field by field:
 *   normal_force = load + 1000*depth, longitudinal_force = omega,
 *   lateral_force = v_y, resistance_torque = 100*radius, sinkage = width,
 *   entry_angle = v_x, exit_angle = rate + 10*support_mode + 100*reserved.
 * Macros make it a bad plugin:
 *   ABI=<n>          report ABI version n
 *   OMIT_EVALUATE    do not export rover_contact_evaluate
 *   CREATE_FAILS     create returns NULL with a message
 *   NEG_NORMAL       return a negative normal force
 *   DESTROY_LOG=".." append a line to that file in destroy
 */
#include "rover_contact.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef ABI
#define ABI ROVER_CONTACT_ABI_VERSION
#endif

typedef struct { double scale; } fixture;

RC_EXPORT uint32_t rover_contact_abi_version(void) { return ABI; }

RC_EXPORT const char* rover_contact_name(void) { return "c-fixture"; }

RC_EXPORT void* rover_contact_create(const double* params, size_t n_params,
                                     char* err, size_t err_len) {
    (void)params;
    (void)n_params;
#ifdef CREATE_FAILS
    if (err && err_len > 0) {
        snprintf(err, err_len, "fixture refuses: parameter 0 = %g must be > 0",
                 n_params > 0 ? params[0] : 0.0);
    }
    return NULL;
#else
    (void)err;
    (void)err_len;
    fixture* f = malloc(sizeof *f);
    if (f) f->scale = 1.0;
    return f;
#endif
}

#ifndef OMIT_EVALUATE
RC_EXPORT int32_t rover_contact_evaluate(void* handle, const rc_input* in,
                                         rc_output* out, char* err,
                                         size_t err_len) {
    (void)handle;
    (void)err;
    (void)err_len;
    out->normal_force = in->load + 1000.0 * in->depth;
#ifdef NEG_NORMAL
    out->normal_force = -5.0;
#endif
    out->longitudinal_force = in->omega;
    out->lateral_force = in->v_y;
    out->resistance_torque = 100.0 * in->radius;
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
