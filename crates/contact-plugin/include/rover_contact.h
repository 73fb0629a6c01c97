/*
 * rover_contact.h — C ABI for third-party tire–soil contact models.
 *
 * ABI version 1.
 *
 * A contact plugin is a shared library (.so / .dylib / .dll) that exports the
 * five functions declared below with C linkage. The rover FMUs load it with
 * dlopen/LoadLibrary (Rust crate `contact-plugin`), check the ABI version,
 * create one model instance from a parameter array, call it for every wheel
 * at every step, and destroy it when the FMU instance is freed.
 *
 * ------------------------------------------------------------------------
 * UNITS, FRAMES AND SIGNS (SI throughout; identical to the Rust `contact`
 * crate)
 *   The contact frame sits at the contact point: x forward along the ground
 *   tangent in the wheel's heading plane, z along the ground normal pointing
 *   out of the ground, y = z × x (to the left).
 *   Inputs:  radius [m] > 0, width [m] > 0, omega [rad/s] (positive rolling
 *            forward: r·omega along +x), v_x, v_y [m/s] (wheel centre
 *            velocity in the contact frame).
 *   Outputs: forces the ground exerts ON THE WHEEL [N]:
 *            normal_force >= 0 along +z, longitudinal_force along +x
 *            (positive = traction), lateral_force along +y;
 *            resistance_torque [N·m] about the axle, positive when it opposes
 *            a positive omega; sinkage [m] (0 on rigid ground);
 *            entry_angle, exit_angle [rad] from the vertical (0 if unused).
 *
 * SUPPORT
 *   support_mode == RC_SUPPORT_PENETRATION: the host's vehicle dynamics give
 *     the geometric penetration `depth` [m] of the rigid wheel profile into
 *     the undeformed ground (negative: wheel above the ground, no contact)
 *     and its rate `rate` [m/s] (positive moving into the ground); the plugin
 *     computes the normal force. `load` is 0 and must be ignored.
 *   support_mode == RC_SUPPORT_LOAD: a test rig imposes the vertical load
 *     `load` [N] >= 0; the plugin returns normal_force == load and the
 *     sinkage at which the ground carries it. `depth`, `rate` are 0 and must
 *     be ignored.
 *   Any other value must be refused with a non-zero status.
 *
 * GUARANTEES MADE BY THE HOST
 *   - Every input field is finite, radius > 0, width > 0, load >= 0.
 *   - `in`, `out` and `handle` are valid, non-NULL, properly aligned pointers
 *     for the duration of the call; `handle` is a value returned by a
 *     successful rover_contact_create of the same library and not yet
 *     destroyed.
 *   - `err` is either NULL (then err_len is 0) or points to err_len writable
 *     bytes.
 *   - rover_contact_destroy is called exactly once per handle, after every
 *     evaluate call on it has returned.
 *
 * REQUIREMENTS ON THE PLUGIN
 *   - THREAD SAFETY: rover_contact_evaluate may be called concurrently from
 *     several threads, on the same handle and on different handles. It must
 *     not modify shared state (treat the instance as immutable after
 *     create) or must synchronise internally. create/destroy may be called
 *     from any thread (not necessarily the one that created the handle).
 *   - Never let an exception, a Rust panic or a longjmp cross the ABI
 *     boundary; never call exit/abort on bad input: report an error instead.
 *   - All outputs must be finite; the host checks and refuses NaN / ±Inf
 *     and a negative normal_force.
 *   - Error messages are written to `err` as NUL-terminated UTF-8 text,
 *     truncated to at most err_len − 1 bytes plus the NUL (nothing is
 *     written when err is NULL or err_len is 0). Messages should name the
 *     offending parameter, its value and the allowed range.
 *   - The plugin performs no I/O on the evaluate path.
 *
 * VERSIONING
 *   ROVER_CONTACT_ABI_VERSION changes whenever a struct layout, a function
 *   signature or the meaning of a field changes; the host refuses a plugin
 *   whose rover_contact_abi_version() differs from the version it was built
 *   for. New versions never reuse the symbol names with new meanings without
 *   bumping the version.
 * ------------------------------------------------------------------------
 */
#ifndef ROVER_CONTACT_H
#define ROVER_CONTACT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Version of this ABI. A plugin returns it from rover_contact_abi_version. */
#define ROVER_CONTACT_ABI_VERSION 1u

/* Values of rc_input.support_mode. */
#define RC_SUPPORT_PENETRATION 0
#define RC_SUPPORT_LOAD 1

/* Return codes of rover_contact_evaluate. Any non-zero value is a failure;
 * the host reports the message written to `err`. */
#define RC_OK 0
#define RC_ERROR 1

#if defined(_WIN32)
#define RC_EXPORT __declspec(dllexport)
#else
#define RC_EXPORT __attribute__((visibility("default")))
#endif

/* What one wheel is doing relative to the ground (72 bytes, 8-byte aligned,
 * no implicit padding). */
typedef struct rc_input {
    double radius;        /* wheel radius, m (> 0) */
    double width;         /* wheel width, m (> 0) */
    double omega;         /* spin rate, rad/s, positive rolling forward */
    double v_x;           /* longitudinal velocity of the wheel centre, m/s */
    double v_y;           /* lateral velocity of the wheel centre, m/s */
    int32_t support_mode; /* RC_SUPPORT_PENETRATION or RC_SUPPORT_LOAD */
    uint32_t reserved;    /* 0; explicit padding, reserved for the host */
    double depth;         /* penetration depth, m (PENETRATION mode) */
    double rate;          /* penetration rate, m/s (PENETRATION mode) */
    double load;          /* imposed vertical load, N >= 0 (LOAD mode) */
} rc_input;

/* The forces and geometry of one wheel's contact (56 bytes). */
typedef struct rc_output {
    double normal_force;       /* N, >= 0, along +z */
    double longitudinal_force; /* N, along +x (traction positive) */
    double lateral_force;      /* N, along +y */
    double resistance_torque;  /* N·m, positive opposing positive omega */
    double sinkage;            /* m, >= 0 (0 on rigid ground) */
    double entry_angle;        /* rad (0 if not applicable) */
    double exit_angle;         /* rad (0 if not applicable) */
} rc_output;

/* Returns ROVER_CONTACT_ABI_VERSION as compiled into the plugin. Must be
 * callable before anything else, without side effects. */
RC_EXPORT uint32_t rover_contact_abi_version(void);

/* Short identifier of the model (NUL-terminated UTF-8, e.g. "linear-slip"),
 * used in log and error messages. The pointer must stay valid until the
 * library is unloaded; the host never frees it. */
RC_EXPORT const char* rover_contact_name(void);

/* Creates a model instance from `n_params` parameters (`params` may be NULL
 * when n_params is 0). The meaning and order of the parameters is defined by
 * each plugin and must be documented by it. Validates them; on failure
 * returns NULL and writes a message to `err`. The instance must stay usable
 * until rover_contact_destroy, independently of the `params` array. */
RC_EXPORT void* rover_contact_create(const double* params, size_t n_params,
                                     char* err, size_t err_len);

/* Computes the contact forces of one wheel. Returns RC_OK (0) and fills
 * every field of *out, or a non-zero code and writes a message to `err`
 * (the content of *out is then ignored). Must be thread-safe (see above). */
RC_EXPORT int32_t rover_contact_evaluate(void* handle, const rc_input* in,
                                         rc_output* out, char* err,
                                         size_t err_len);

/* Frees an instance returned by rover_contact_create. NULL is a no-op. */
RC_EXPORT void rover_contact_destroy(void* handle);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* ROVER_CONTACT_H */
