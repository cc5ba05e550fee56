/*
 * The C side of runtime/cli/tests/c_lib.rs: a program linked against the library that
 * `faac emit --c-lib DIR/emitted rules/faac.fz tipper.fis hybrid_blocks.fll` wrote and built.
 *
 * Reads lines `SYSTEM x0 x1 ...` (decimal, nan, inf) on stdin; for each, evaluates the system by
 * a fresh engine (SYSTEM_eval) and by the system's one engine in sequence (SYSTEM_process), and
 * prints `e BITS... p BITS...` (the outputs' f64 bit patterns in hex). A line `restart SYSTEM`
 * restarts that engine. First prints `systems NAME:N:K ...` from the header's macros and checks
 * the error codes (null pointers), exiting 1 if one is wrong.
 */
#include "emitted.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SYSTEM(s, S)                                                                                           \
    static emitted_##s##_engine *engine_##s;                                                               \
    static int32_t eval_##s(const double *in, double *out) { return emitted_##s##_eval(in, out); }         \
    static int32_t process_##s(const double *in, double *out) { return emitted_##s##_process(engine_##s, in, out); } \
    static int32_t new_##s(void) { return emitted_##s##_new(&engine_##s); }                                \
    static int32_t restart_##s(void) { return emitted_##s##_restart(engine_##s); }                         \
    static int32_t free_##s(void) { return emitted_##s##_free(engine_##s); }                               \
    static int32_t null_##s(void) {                                                                        \
        double in[EMITTED_##S##_INPUTS] = {0}, out[EMITTED_##S##_OUTPUTS];                                 \
        int bad = emitted_##s##_eval(NULL, out) != EMITTED_STATUS_NULL_POINTER                             \
                  || emitted_##s##_eval(in, NULL) != EMITTED_STATUS_NULL_POINTER                           \
                  || emitted_##s##_process(NULL, in, out) != EMITTED_STATUS_NULL_POINTER                   \
                  || emitted_##s##_process(engine_##s, NULL, out) != EMITTED_STATUS_NULL_POINTER           \
                  || emitted_##s##_new(NULL) != EMITTED_STATUS_NULL_POINTER                                \
                  || emitted_##s##_restart(NULL) != EMITTED_STATUS_NULL_POINTER                            \
                  || emitted_##s##_free(NULL) != EMITTED_STATUS_OK;                                        \
        return bad;                                                                                        \
    }

SYSTEM(mafm, MAFM)
SYSTEM(dmrfm, DMRFM)
SYSTEM(rqsfm, RQSFM)
SYSTEM(tipper, TIPPER)
SYSTEM(hybrid_blocks, HYBRID_BLOCKS)

struct entry {
    const char *name;
    int n, k;
    int32_t (*eval)(const double *, double *);
    int32_t (*process)(const double *, double *);
    int32_t (*create)(void);
    int32_t (*restart)(void);
    int32_t (*destroy)(void);
    int32_t (*nulls)(void);
};

#define ENTRY(s, S) {#s, EMITTED_##S##_INPUTS, EMITTED_##S##_OUTPUTS, eval_##s, process_##s, new_##s, restart_##s, free_##s, null_##s}

static const struct entry systems[] = {
    ENTRY(mafm, MAFM), ENTRY(dmrfm, DMRFM), ENTRY(rqsfm, RQSFM), ENTRY(tipper, TIPPER), ENTRY(hybrid_blocks, HYBRID_BLOCKS),
};
#define COUNT (sizeof systems / sizeof systems[0])

static const struct entry *find(const char *name) {
    for (size_t i = 0; i < COUNT; i++)
        if (strcmp(systems[i].name, name) == 0) return &systems[i];
    return NULL;
}

static void print_bits(char tag, const double *v, int k) {
    printf(" %c", tag);
    for (int i = 0; i < k; i++) {
        uint64_t b;
        memcpy(&b, &v[i], sizeof b);
        printf(" %" PRIx64, b);
    }
}

int main(void) {
    printf("systems");
    for (size_t i = 0; i < COUNT; i++) {
        const struct entry *e = &systems[i];
        printf(" %s:%d:%d", e->name, e->n, e->k);
        if (e->create() != EMITTED_STATUS_OK || e->nulls()) {
            fprintf(stderr, "FAIL %s: an error code is wrong\n", e->name);
            return 1;
        }
    }
    printf("\n");
    if (strcmp(emitted_status_message(EMITTED_STATUS_NULL_POINTER), "a pointer argument that must not be null is null") != 0
        || strcmp(emitted_status_message(-7), "unknown status code") != 0) {
        fprintf(stderr, "FAIL status messages\n");
        return 1;
    }
    char line[4096];
    while (fgets(line, sizeof line, stdin) != NULL) {
        char name[128];
        int used = 0;
        if (sscanf(line, "restart %127s", name) == 1) {
            const struct entry *e = find(name);
            if (e == NULL || e->restart() != EMITTED_STATUS_OK) return 1;
            continue;
        }
        if (sscanf(line, "%127s%n", name, &used) != 1) continue;
        const struct entry *e = find(name);
        if (e == NULL) {
            fprintf(stderr, "unknown system %s\n", name);
            return 1;
        }
        double in[16], fresh[16], seq[16];
        char *p = line + used;
        for (int i = 0; i < e->n; i++) in[i] = strtod(p, &p);
        if (e->eval(in, fresh) != EMITTED_STATUS_OK || e->process(in, seq) != EMITTED_STATUS_OK) return 1;
        printf("%s", name);
        print_bits('e', fresh, e->k);
        print_bits('p', seq, e->k);
        printf("\n");
    }
    for (size_t i = 0; i < COUNT; i++)
        if (systems[i].destroy() != EMITTED_STATUS_OK) return 1;
    return 0;
}
