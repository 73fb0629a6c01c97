/* Host-side FMI 2.0 callbacks for fmu-runner.
 *
 * The fmi2CallbackLogger is variadic, which stable Rust cannot define. This
 * file formats the message with vsnprintf and forwards the finished text to a
 * Rust function whose pointer is the first field of the component environment
 * (so no C-to-Rust symbol linkage is needed). Memory callbacks map to
 * calloc/free. */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*fmu_runner_forward_fn)(void *env, const char *instance, int status,
                                      const char *category, const char *message);

/* Layout shared with Rust (#[repr(C)] struct LogContext): first field only. */
typedef struct {
    fmu_runner_forward_fn forward;
} fmu_runner_env_head;

void fmu_runner_logger(void *env, const char *instance, int status, const char *category,
                       const char *format, ...) {
    char stack_buf[1024];
    va_list ap;
    int n;
    fmu_runner_env_head *head = (fmu_runner_env_head *)env;

    if (head == NULL || head->forward == NULL) {
        return;
    }
    if (format == NULL) {
        head->forward(env, instance, status, category, "");
        return;
    }
    va_start(ap, format);
    n = vsnprintf(stack_buf, sizeof stack_buf, format, ap);
    va_end(ap);
    if (n < 0) {
        head->forward(env, instance, status, category, format);
        return;
    }
    if ((size_t)n < sizeof stack_buf) {
        head->forward(env, instance, status, category, stack_buf);
        return;
    }
    {
        char *heap_buf = (char *)malloc((size_t)n + 1);
        if (heap_buf == NULL) {
            /* Out of memory: forward the truncated text. */
            head->forward(env, instance, status, category, stack_buf);
            return;
        }
        va_start(ap, format);
        vsnprintf(heap_buf, (size_t)n + 1, format, ap);
        va_end(ap);
        head->forward(env, instance, status, category, heap_buf);
        free(heap_buf);
    }
}

void *fmu_runner_allocate(size_t nobj, size_t size) {
    /* The standard allows nobj == 0 or size == 0; calloc may return NULL then,
       so ask for at least one byte. */
    if (nobj == 0 || size == 0) {
        return calloc(1, 1);
    }
    return calloc(nobj, size);
}

void fmu_runner_free(void *obj) { free(obj); }
