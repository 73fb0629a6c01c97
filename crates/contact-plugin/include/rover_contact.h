/*
 * rover_contact.h — C ABI for third-party tire–soil contact models.
 *
 * ABI version 2. This header is the whole contract between a contact plugin
 * and the host (the rover FMUs, through the Rust crate `contact-plugin`):
 * nothing a plugin must do is written anywhere else.
 *
 * A contact plugin is a shared library (.so / .dylib / .dll) that exports the
 * seven functions declared below with C linkage. The host loads it with
 * dlopen/LoadLibrary, checks the ABI version, reads the parameter
 * declarations, checks the parameter values against them, creates one model
 * instance, calls it for every wheel at every internal step, and destroys it
 * when the FMU instance is freed.
 *
 * ========================================================================
 * 1. UNITS, FRAMES AND SIGNS (SI throughout)
 *   The contact frame sits at the contact point: x forward along the ground
 *   tangent in the wheel's heading plane, z along the ground normal pointing
 *   out of the ground, y = z × x (to the left).
 *   Inputs:  radius [m] > 0, width [m] > 0, omega [rad/s] (spin rate,
 *            positive rolling forward: the circumferential speed r·omega
 *            points along +x), v_x, v_y [m/s] (velocity of the wheel centre
 *            in the contact frame; v_x > 0 moving forward, v_y > 0 to the
 *            left).
 *   Outputs: forces the ground exerts ON THE WHEEL, in N:
 *            normal_force >= 0 along +z,
 *            longitudinal_force Fx along +x (positive = traction, pushing
 *            the vehicle forward; the drawbar pull of a test rig),
 *            lateral_force Fy along +y;
 *            resistance_torque [N·m]: the moment of the ground's forces
 *            about the axle, positive when it opposes a positive omega (in
 *            steady state it equals the torque the motor supplies; see the
 *            TORQUE RULE below);
 *            sinkage [m] >= 0 below the undeformed surface (0 on rigid
 *            ground); entry_angle, exit_angle [rad] from the vertical
 *            through the axle, front and rear edge of the contact arc (0 if
 *            the model has no arc).
 *   The host applies Fx and Fy at the contact point, Fn along the ground
 *   normal, and -resistance_torque to the wheel's spin axis.
 *
 * 2. THE TORQUE RULE (a requirement, not advice)
 *   resistance_torque MUST include the moment of the longitudinal force
 *   about the axle. For a force Fx acting at the contact point, a distance
 *   r below the axle, that moment is Fx·r; add any rolling-resistance
 *   moment M_rr (sign of omega, opposing the spin):
 *
 *       resistance_torque = Fx·r + M_rr,        M_rr·omega >= 0.
 *
 *   A terramechanics model integrates the shear stress over the contact arc
 *   instead (T = r²·b·∫τ dθ); the same energy requirement holds.
 *
 *   Why: the ground is passive; it can dissipate energy, never create it.
 *   The power the wheel and the vehicle put into the contact is
 *
 *       P_contact = resistance_torque·omega − Fx·v_x − Fy·v_y,
 *
 *   and every plugin must give P_contact >= 0 (up to the elastic energy
 *   stored in a normal spring, which it gives back). With the rule above,
 *   P_contact = Fx·(r·omega − v_x) + M_rr·omega − Fy·v_y: each term is >= 0
 *   whenever traction has the sign of the slip velocity r·omega − v_x (any
 *   friction or slip law), the rolling resistance opposes the spin and the
 *   lateral force opposes the side slip. In steady state the motor torque
 *   equals resistance_torque, so the motor power tau·omega = Fx·v_x +
 *   dissipated power >= Fx·v_x: the motor pays for every joule the traction
 *   does on the vehicle.
 *
 *   A plugin that returns the traction Fx but omits Fx·r from
 *   resistance_torque pushes the vehicle forward for free: the wheel spins
 *   up without load, the motor supplies almost nothing, and Fx·v_x appears
 *   from nowhere. Written from a header that did not state this rule, a
 *   plugin made the MER-class rover gain 138 J of potential energy from
 *   46 J of motor work on a climb. The host cannot repair such a plugin;
 *   the test suite detects it with an energy balance (motor work >= gain of
 *   potential + kinetic energy).
 *
 * 3. SUPPORT
 *   support_mode == RC_SUPPORT_PENETRATION: the host's vehicle dynamics give
 *     the geometric penetration `depth` [m] of the rigid wheel profile into
 *     the undeformed ground (negative: wheel above the ground, no contact:
 *     return zero forces) and its rate `rate` [m/s] (positive moving into
 *     the ground); the plugin computes the normal force. `load` is 0 and
 *     must be ignored.
 *   support_mode == RC_SUPPORT_LOAD: a test rig imposes the vertical load
 *     `load` [N] >= 0; the plugin returns normal_force == load and the
 *     sinkage at which the ground carries it. `depth`, `rate` are 0 and must
 *     be ignored.
 *   Any other value must be refused with a non-zero status.
 *
 * 4. PARAMETERS: DECLARED BY THE PLUGIN
 *   A plugin declares its parameters: rover_contact_parameter_count() says
 *   how many (0 .. RC_MAX_PARAMETERS), rover_contact_parameter_info(i, &info)
 *   fills the name, unit, description, default and inclusive range
 *   [min, max] of parameter i. The host reads every declaration once, after
 *   the version check, and refuses the plugin (naming the index and the
 *   problem) when a call fails or a declaration is inconsistent: NULL or
 *   non-UTF-8 text, an empty or repeated name, a NaN bound, min > max, a
 *   default that is not finite or lies outside [min, max].
 *   rover_contact_create then receives EXACTLY parameter_count values, in
 *   declaration order, each finite and within its declared [min, max]: the
 *   host refuses anything else before calling the plugin, so create only
 *   has to check combinations of parameters (and may refuse them with a
 *   message).
 *
 *   How the FMUs fill the parameters (documented here so that plugin authors
 *   know what their users see):
 *   - The FMUs have eight Real parameter slots contact.plugin.p1 .. p8 (a
 *     plugin declaring more is refused). Slot pK carries declared parameter
 *     K−1. The slots' start values are 0.
 *   - Values are values: the FMU never asks whether the host wrote a slot
 *     (hosts that write every start value get the same result).
 *   - If EVERY slot is 0, the plugin runs on its declared defaults.
 *     Otherwise each declared slot is passed as it is; a value outside the
 *     declared range is refused (fmi2Error at initialization, naming the
 *     slot, the plugin's parameter name and unit, the value, the range and
 *     the plugin's default); a nonzero value in a slot the plugin does not
 *     declare is refused the same way. No slot is ever ignored.
 *   - The FMU logs (status OK, category logEvents, when debug logging is
 *     on) the table "contact.plugin.pK -> name [unit] = value".
 *
 * 5. GUARANTEES MADE BY THE HOST
 *   - Every input field is finite, radius > 0, width > 0, load >= 0.
 *   - `in`, `out`, `info` and `handle` are valid, non-NULL, properly aligned
 *     pointers for the duration of the call; `handle` is a value returned by
 *     a successful rover_contact_create of the same library and not yet
 *     destroyed.
 *   - `err` is either NULL (then err_len is 0) or points to err_len writable
 *     bytes.
 *   - rover_contact_destroy is called exactly once per handle, after every
 *     evaluate call on it has returned.
 *
 * 6. REQUIREMENTS ON THE PLUGIN
 *   - THE TORQUE RULE of section 2.
 *   - THREAD SAFETY: rover_contact_evaluate may be called concurrently from
 *     several threads, on the same handle and on different handles. It must
 *     not modify shared state (treat the instance as immutable after
 *     create) or must synchronise internally. create/destroy may be called
 *     from any thread (not necessarily the one that created the handle).
 *     rover_contact_abi_version, _name, _parameter_count and
 *     _parameter_info are pure: same answer every call, no side effects.
 *   - Never let an exception, a Rust panic or a longjmp cross the ABI
 *     boundary; never call exit/abort on bad input: report an error instead.
 *   - All outputs must be finite and normal_force, sinkage >= 0. The host
 *     checks every answer: a non-finite field or a negative normal force or
 *     sinkage is a fault of the plugin and gives fmi2Error (at
 *     initialization and during a step, in every FMU) with a message naming
 *     the plugin and the field.
 *   - Error messages are written to `err` as NUL-terminated UTF-8 text,
 *     truncated to at most err_len − 1 bytes plus the NUL (nothing is
 *     written when err is NULL or err_len is 0). Messages should name the
 *     offending parameter, its value and the allowed range.
 *   - The plugin performs no I/O on the evaluate path.
 *
 * 7. LOCATING A PLUGIN
 *   contact.plugin.path is an absolute path, a path relative to the FMU's
 *   resources/ directory, or a bare library name without prefix and suffix
 *   (no '/', '\' or '.'): "my_model" is looked up in resources/ as
 *   libmy_model.so on Linux, my_model.dll on Windows, libmy_model.dylib on
 *   macOS, so one setting works on every platform.
 *
 * 8. VERSIONING
 *   ROVER_CONTACT_ABI_VERSION changes whenever a struct layout, a function
 *   signature or the meaning of a field changes; the host refuses a plugin
 *   whose rover_contact_abi_version() differs from the version it was built
 *   for, naming both versions. Version 1 (no parameter declarations, the
 *   number of parameters chosen by the user) is refused: rebuild a v1
 *   plugin against this header and add the two declaration functions.
 * ========================================================================
 */
#ifndef ROVER_CONTACT_H
#define ROVER_CONTACT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Version of this ABI. A plugin returns it from rover_contact_abi_version. */
#define ROVER_CONTACT_ABI_VERSION 2u

/* The most parameters a plugin may declare (the FMUs offer 8 slots). */
#define RC_MAX_PARAMETERS 8u

/* Values of rc_input.support_mode. */
#define RC_SUPPORT_PENETRATION 0
#define RC_SUPPORT_LOAD 1

/* Return codes. Any non-zero value is a failure; the host reports the
 * message written to `err`. */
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
    double resistance_torque;  /* N·m, positive opposing positive omega;
                                  includes Fx·r (THE TORQUE RULE) */
    double sinkage;            /* m, >= 0 (0 on rigid ground) */
    double entry_angle;        /* rad (0 if not applicable) */
    double exit_angle;         /* rad (0 if not applicable) */
} rc_output;

/* One declared parameter (pointers first: 3 pointers + 3 doubles). The
 * strings must stay valid until the library is unloaded; the host copies
 * them and never frees them. */
typedef struct rc_parameter_info {
    const char* name;        /* identifier, e.g. "normal_stiffness": ASCII
                                letters, digits and '_', unique, non-empty */
    const char* unit;        /* unit as in FMI unit strings: "N/m", "N.s/m",
                                "1" for dimensionless */
    const char* description; /* one sentence (may be empty, not NULL) */
    double default_value;    /* finite, within [min, max] */
    double min;              /* inclusive lower bound (-HUGE_VAL: none) */
    double max;              /* inclusive upper bound (HUGE_VAL: none) */
} rc_parameter_info;

/* Returns ROVER_CONTACT_ABI_VERSION as compiled into the plugin. Must be
 * callable before anything else, without side effects. */
RC_EXPORT uint32_t rover_contact_abi_version(void);

/* Short identifier of the model (NUL-terminated UTF-8, e.g. "linear-slip"),
 * used in log and error messages. The pointer must stay valid until the
 * library is unloaded; the host never frees it. */
RC_EXPORT const char* rover_contact_name(void);

/* Number of parameters the plugin takes, 0 .. RC_MAX_PARAMETERS. */
RC_EXPORT uint32_t rover_contact_parameter_count(void);

/* Fills *info with the declaration of parameter `index` (0-based) and
 * returns RC_OK, or returns a non-zero code when index >= the count. */
RC_EXPORT int32_t rover_contact_parameter_info(uint32_t index,
                                               rc_parameter_info* info);

/* Creates a model instance from `n_params` parameters, in declaration order
 * (`params` may be NULL when n_params is 0). The host guarantees n_params ==
 * rover_contact_parameter_count() and every value finite and within its
 * declared range (section 4). May refuse a combination: then returns NULL
 * and writes a message to `err`. The instance must stay usable until
 * rover_contact_destroy, independently of the `params` array. */
RC_EXPORT void* rover_contact_create(const double* params, size_t n_params,
                                     char* err, size_t err_len);

/* Computes the contact forces of one wheel. Returns RC_OK (0) and fills
 * every field of *out, or a non-zero code and writes a message to `err`
 * (the content of *out is then ignored). Must be thread-safe (section 6)
 * and obey THE TORQUE RULE (section 2). */
RC_EXPORT int32_t rover_contact_evaluate(void* handle, const rc_input* in,
                                         rc_output* out, char* err,
                                         size_t err_len);

/* Frees an instance returned by rover_contact_create. NULL is a no-op. */
RC_EXPORT void rover_contact_destroy(void* handle);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* ROVER_CONTACT_H */
