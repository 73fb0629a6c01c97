/* fmuhost: a minimal FMI 2.0 Co-Simulation host for Windows (built with
 * mingw-w64, run under wine by tests/test_win64.py).
 *
 *   fmuhost.exe --dll PATH --xml
 *       prints the text of the DLL's fmi2rs_model_description()
 *   fmuhost.exe --dll PATH --guid GUID --resources URI --step H --steps N
 *               [--start T0] [--set T:VR=VALUE]... [--out T:VR[,T:VR]...]
 *       T is r (Real), i (Integer), b (Boolean, 0/1) or s (String); VR the
 *       value reference. Calls, in order: fmi2Instantiate (logging on, a
 *       logger callback printing to stderr), fmi2SetupExperiment(T0, stop =
 *       T0 + N*H), the --set values in command-line order, Enter/Exit
 *       InitializationMode, then N times fmi2DoStep(T0 + k*H, H). Prints CSV
 *       to stdout: a header `time,<T:VR>...`, one row after initialization
 *       and one after every step; Reals as %.17g (round-trip exact).
 *
 * Exit status: 0 done; 1 bad command line or DLL/symbol not loadable;
 * 2 an FMI call answered fmi2Error/fmi2Fatal; 3 fmi2DoStep answered
 * fmi2Discard (the rows up to the last good step are printed).
 */
#include <fcntl.h>
#include <io.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <windows.h>

/* FMI 2.0 types (fmi2TypesPlatform.h / fmi2FunctionTypes.h, standard §2.1). */
typedef void *Component;
typedef unsigned int ValueRef;
typedef int Status; /* 0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal, 5 Pending */
typedef void (*Logger)(void *env, const char *instance, Status status,
                       const char *category, const char *message, ...);
typedef struct {
    Logger logger;
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void (*step_finished)(void *, Status);
    void *environment;
} Callbacks;

typedef Component (*InstantiateFn)(const char *, int, const char *, const char *,
                                   const Callbacks *, int, int);
typedef void (*FreeInstanceFn)(Component);
typedef Status (*SetupExperimentFn)(Component, int, double, double, int, double);
typedef Status (*ComponentFn)(Component);
typedef Status (*SetRealFn)(Component, const ValueRef *, size_t, const double *);
typedef Status (*SetIntegerFn)(Component, const ValueRef *, size_t, const int *);
typedef Status (*SetStringFn)(Component, const ValueRef *, size_t, const char *const *);
typedef Status (*GetRealFn)(Component, const ValueRef *, size_t, double *);
typedef Status (*GetIntegerFn)(Component, const ValueRef *, size_t, int *);
typedef Status (*DoStepFn)(Component, double, double, int);
typedef const char *(*DescriptionFn)(void);

static const char *STATUS_NAMES[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};

static const char *status_name(Status s) {
    return (s >= 0 && s <= 5) ? STATUS_NAMES[s] : "unknown";
}

static void logger(void *env, const char *instance, Status status, const char *category,
                   const char *message, ...) {
    (void)env;
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%s] %s %s: ", status_name(status), instance ? instance : "",
            category ? category : "");
    vfprintf(stderr, message ? message : "", args);
    fputc('\n', stderr);
    va_end(args);
}

static void die(int code, const char *fmt, ...) {
    va_list args;
    va_start(args, fmt);
    fputs("fmuhost: ", stderr);
    vfprintf(stderr, fmt, args);
    fputc('\n', stderr);
    va_end(args);
    fflush(stdout);
    exit(code);
}

static HMODULE dll;

static FARPROC symbol(const char *name) {
    FARPROC f = GetProcAddress(dll, name);
    if (!f) {
        die(1, "the DLL does not export %s", name);
    }
    return f;
}

/* A typed value reference "T:VR" (T one of r, i, b, s). */
typedef struct {
    char type;
    ValueRef vr;
    const char *text; /* the spec as given, for the CSV header */
} Ref;

static Ref parse_ref(const char *spec, const char **rest) {
    Ref r = {0, 0, spec};
    char *end = NULL;
    if (spec[0] == '\0' || !strchr("ribs", spec[0]) || spec[1] != ':') {
        die(1, "'%s': a variable is T:VR with T one of r, i, b, s", spec);
    }
    r.type = spec[0];
    unsigned long vr = strtoul(spec + 2, &end, 10);
    if (end == spec + 2 || vr > 0xffffffffUL) {
        die(1, "'%s': the value reference must be an unsigned integer", spec);
    }
    r.vr = (ValueRef)vr;
    *rest = end;
    return r;
}

static void check(const char *call, Status s) {
    if (s == 2) {
        die(3, "%s answered fmi2Discard", call);
    }
    if (s > 2) {
        die(2, "%s answered fmi2%s", call, status_name(s));
    }
}

static double parse_double(const char *what, const char *text) {
    char *end = NULL;
    double v = strtod(text, &end);
    if (end == text || *end != '\0') {
        die(1, "%s '%s' is not a number", what, text);
    }
    return v;
}

static long parse_long(const char *what, const char *text) {
    char *end = NULL;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0') {
        die(1, "%s '%s' is not an integer", what, text);
    }
    return v;
}

#define MAX_VARS 512

int main(int argc, char **argv) {
    const char *dll_path = NULL, *guid = NULL, *resources = NULL;
    double h = 0.0, t0 = 0.0;
    long steps = -1;
    int xml = 0;
    const char *sets[MAX_VARS];
    int n_sets = 0;
    Ref outs[MAX_VARS];
    int n_outs = 0;

    /* Byte-exact output: no "\n" -> "\r\n" translation. */
    _setmode(_fileno(stdout), _O_BINARY);
    for (int a = 1; a < argc; a++) {
        const char *arg = argv[a];
        int has_value = a + 1 < argc;
        if (strcmp(arg, "--xml") == 0) {
            xml = 1;
        } else if (!has_value) {
            die(1, "'%s' needs a value (or is unknown)", arg);
        } else if (strcmp(arg, "--dll") == 0) {
            dll_path = argv[++a];
        } else if (strcmp(arg, "--guid") == 0) {
            guid = argv[++a];
        } else if (strcmp(arg, "--resources") == 0) {
            resources = argv[++a];
        } else if (strcmp(arg, "--step") == 0) {
            h = parse_double("--step", argv[++a]);
        } else if (strcmp(arg, "--start") == 0) {
            t0 = parse_double("--start", argv[++a]);
        } else if (strcmp(arg, "--steps") == 0) {
            steps = parse_long("--steps", argv[++a]);
        } else if (strcmp(arg, "--set") == 0) {
            if (n_sets == MAX_VARS) {
                die(1, "more than %d --set", MAX_VARS);
            }
            sets[n_sets++] = argv[++a];
        } else if (strcmp(arg, "--out") == 0) {
            char *list = argv[++a];
            for (char *item = strtok(list, ","); item; item = strtok(NULL, ",")) {
                const char *rest = NULL;
                if (n_outs == MAX_VARS) {
                    die(1, "more than %d outputs", MAX_VARS);
                }
                outs[n_outs] = parse_ref(item, &rest);
                if (*rest != '\0' || outs[n_outs].type == 's') {
                    die(1, "output '%s' must be r:VR, i:VR or b:VR", item);
                }
                n_outs++;
            }
        } else {
            die(1, "unknown option '%s'", arg);
        }
    }
    if (!dll_path) {
        die(1, "--dll PATH is required");
    }
    dll = LoadLibraryA(dll_path);
    if (!dll) {
        die(1, "LoadLibrary(%s) failed with Windows error %lu", dll_path,
            (unsigned long)GetLastError());
    }
    if (xml) {
        const char *text = ((DescriptionFn)(void (*)(void))symbol("fmi2rs_model_description"))();
        if (!text) {
            die(2, "fmi2rs_model_description returned NULL");
        }
        fputs(text, stdout);
        return 0;
    }
    if (!guid || !resources || !(h > 0.0) || steps < 0) {
        die(1, "--guid, --resources, --step H > 0 and --steps N >= 0 are required");
    }

#define LOAD(type, name) ((type)(void (*)(void))symbol(name))
    InstantiateFn instantiate = LOAD(InstantiateFn, "fmi2Instantiate");
    FreeInstanceFn free_instance = LOAD(FreeInstanceFn, "fmi2FreeInstance");
    SetupExperimentFn setup = LOAD(SetupExperimentFn, "fmi2SetupExperiment");
    ComponentFn enter_init = LOAD(ComponentFn, "fmi2EnterInitializationMode");
    ComponentFn exit_init = LOAD(ComponentFn, "fmi2ExitInitializationMode");
    ComponentFn terminate = LOAD(ComponentFn, "fmi2Terminate");
    SetRealFn set_real = LOAD(SetRealFn, "fmi2SetReal");
    SetIntegerFn set_integer = LOAD(SetIntegerFn, "fmi2SetInteger");
    SetIntegerFn set_boolean = LOAD(SetIntegerFn, "fmi2SetBoolean");
    SetStringFn set_string = LOAD(SetStringFn, "fmi2SetString");
    GetRealFn get_real = LOAD(GetRealFn, "fmi2GetReal");
    GetIntegerFn get_integer = LOAD(GetIntegerFn, "fmi2GetInteger");
    GetIntegerFn get_boolean = LOAD(GetIntegerFn, "fmi2GetBoolean");
    DoStepFn do_step = LOAD(DoStepFn, "fmi2DoStep");

    Callbacks cb = {logger, calloc, free, NULL, NULL};
    Component c = instantiate("fmuhost", 1 /* fmi2CoSimulation */, guid, resources, &cb,
                              0 /* visible */, 1 /* loggingOn */);
    if (!c) {
        die(2, "fmi2Instantiate returned NULL");
    }
    check("fmi2SetupExperiment", setup(c, 0, 0.0, t0, 1, t0 + (double)steps * h));
    for (int k = 0; k < n_sets; k++) {
        const char *rest = NULL;
        Ref r = parse_ref(sets[k], &rest);
        if (*rest != '=') {
            die(1, "'%s': a setting is T:VR=VALUE", sets[k]);
        }
        const char *value = rest + 1;
        char call[64];
        snprintf(call, sizeof call, "fmi2Set* of %s", sets[k]);
        if (r.type == 'r') {
            double v = parse_double(sets[k], value);
            check(call, set_real(c, &r.vr, 1, &v));
        } else if (r.type == 'i') {
            int v = (int)parse_long(sets[k], value);
            check(call, set_integer(c, &r.vr, 1, &v));
        } else if (r.type == 'b') {
            int v = (int)parse_long(sets[k], value);
            check(call, set_boolean(c, &r.vr, 1, &v));
        } else {
            check(call, set_string(c, &r.vr, 1, &value));
        }
    }
    check("fmi2EnterInitializationMode", enter_init(c));
    check("fmi2ExitInitializationMode", exit_init(c));

    printf("time");
    for (int k = 0; k < n_outs; k++) {
        printf(",%s", outs[k].text);
    }
    printf("\n");
    for (long step = 0; step <= steps; step++) {
        double t = t0 + (double)step * h;
        if (step > 0) {
            check("fmi2DoStep", do_step(c, t0 + (double)(step - 1) * h, h, 1));
        }
        printf("%.17g", t);
        for (int k = 0; k < n_outs; k++) {
            if (outs[k].type == 'r') {
                double v;
                check("fmi2GetReal", get_real(c, &outs[k].vr, 1, &v));
                printf(",%.17g", v);
            } else {
                int v;
                GetIntegerFn get = outs[k].type == 'i' ? get_integer : get_boolean;
                check("fmi2GetInteger/Boolean", get(c, &outs[k].vr, 1, &v));
                printf(",%d", v);
            }
        }
        printf("\n");
    }
    check("fmi2Terminate", terminate(c));
    free_instance(c);
    return 0;
}
