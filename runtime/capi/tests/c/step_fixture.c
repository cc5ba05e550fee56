/*
 * The C test of libfaac (run by .ci/steps/c_api.sh, linked statically and dynamically).
 *
 * Replays tests/fixtures/sim_steps.txt, the controller inputs the Rust simulation recorded with
 * the controller's outputs (runtime/capi/tests/it/fixture.rs), through the C API, and checks
 * that every output is the recorded one bit for bit (the f64 bit patterns are compared). Then
 * checks the error codes: null pointers, bad names, a non-finite input. Prints a summary;
 * exits 1 on any difference.
 *
 * usage: step_fixture FIXTURE
 */
#include "faac.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;
static int checks = 0;

#define CHECK(cond, ...)                                              \
    do {                                                              \
        checks++;                                                     \
        if (!(cond)) {                                                \
            failures++;                                               \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);      \
            fprintf(stderr, __VA_ARGS__);                             \
            fputc('\n', stderr);                                      \
        }                                                             \
    } while (0)

static uint64_t bits(double v) {
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    return b;
}

/* The state's 20 doubles, in FaacState field order (the fixture's order). */
static void state_doubles(const FaacState *s, double out[20]) {
    const double v[20] = {s->x_c[0], s->x_c[1], s->x_c[2], s->lambda_m3, s->r_md, s->lambda_d3,
                          s->lambda_k3, s->lambda_s, s->tank, s->eta_t, s->beta_r, s->beta_f,
                          s->beta_m, s->eps, s->std, s->f_e, s->dfe, s->d_lambda_m3, s->d_r_md,
                          s->d_lambda_s};
    memcpy(out, v, sizeof v);
}

static int state_flags(const FaacState *s) {
    return (s->valid ? 1 : 0) | (s->in_contact ? 2 : 0) | (s->maps_ran ? 4 : 0) | (s->recovering ? 8 : 0);
}

/* Reads n hex bit patterns from *cursor into out; returns 0 if one is missing. */
static int read_hex(char **cursor, double *out, int n) {
    for (int i = 0; i < n; i++) {
        char *end;
        uint64_t b = strtoull(*cursor, &end, 16);
        if (end == *cursor) return 0;
        memcpy(&out[i], &b, sizeof b);
        *cursor = end;
    }
    return 1;
}

/* Skips spaces and one '|'; returns 0 if there is none. */
static int skip_bar(char **cursor) {
    while (**cursor == ' ') (*cursor)++;
    if (**cursor != '|') return 0;
    (*cursor)++;
    return 1;
}

struct run {
    char name[64], variant[64];
    long steps, done;
    long values, differ;
    FaacController *c;
};

static void finish(struct run *r) {
    if (r->c == NULL) return;
    printf("  %-12s variant %-6s %4ld steps, %6ld of %6ld values bit-identical\n", r->name, r->variant,
           r->done, r->values - r->differ, r->values);
    CHECK(r->done == r->steps, "%s: %ld steps of %ld", r->name, r->done, r->steps);
    CHECK(faac_controller_free(r->c) == FAAC_STATUS_OK, "free");
    r->c = NULL;
}

static void start(struct run *r, char *rest) {
    double pose[12];
    CHECK(read_hex(&rest, pose, 12), "%s: bad start line", r->name);
    FaacStatus s = faac_controller_new(r->variant, pose, pose + 3, &r->c);
    CHECK(s == FAAC_STATUS_OK, "%s: create: %s", r->name, faac_status_message(s));
}

/* One fixture step: step, read the state, compare x_c, the 20 doubles and the flags. */
static void step(struct run *r, char *rest, long line) {
    double in[21], want[20], got[20], x_c[3];
    int ok = read_hex(&rest, in, 21) && skip_bar(&rest) && read_hex(&rest, want, 20) && skip_bar(&rest);
    CHECK(ok, "line %ld: bad step line", line);
    if (!ok || r->c == NULL) return;
    int want_flags = (int)strtol(rest, NULL, 10);
    FaacStatus s = faac_controller_step(r->c, in, in + 3, in + 6, in + 9, in + 12, x_c);
    CHECK(s == FAAC_STATUS_OK, "line %ld: step: %s", line, faac_status_message(s));
    FaacState st;
    CHECK(faac_controller_state(r->c, &st) == FAAC_STATUS_OK, "line %ld: state", line);
    state_doubles(&st, got);
    long before = r->differ;
    for (int i = 0; i < 20; i++) r->differ += bits(got[i]) != bits(want[i]);
    for (int i = 0; i < 3; i++) r->differ += bits(x_c[i]) != bits(want[i]);
    r->differ += state_flags(&st) != want_flags;
    r->values += 24;
    if (r->differ != before && before == 0) {
        fprintf(stderr, "FAIL %s step %ld (line %ld): first difference, e.g. x_c[2] %.17g vs %.17g\n", r->name,
                r->done, line, got[2], want[2]);
        failures++;
    }
    r->done++;
}

/* Replays every run of the fixture; returns the number of values compared. */
static long replay(FILE *f, long *differ) {
    static char buf[8192];
    struct run r = {{0}, {0}, 0, 0, 0, 0, NULL};
    long line = 0, values = 0;
    *differ = 0;
    while (fgets(buf, sizeof buf, f) != NULL) {
        line++;
        if (buf[0] == '#' || buf[0] == '\n') continue;
        if (strncmp(buf, "run ", 4) == 0) {
            finish(&r);
            values += r.values;
            *differ += r.differ;
            memset(&r, 0, sizeof r);
            CHECK(sscanf(buf, "run %63s %63s %ld", r.name, r.variant, &r.steps) == 3, "line %ld: bad run line", line);
        } else if (strncmp(buf, "start ", 6) == 0) {
            start(&r, buf + 6);
        } else if (buf[0] == 's' && buf[1] == ' ') {
            step(&r, buf + 2, line);
        } else {
            CHECK(0, "line %ld: unexpected line", line);
        }
    }
    finish(&r);
    *differ += r.differ;
    return values + r.values;
}

/* The error model: codes, never a crash, nothing changed by a refused call. */
static void error_paths(void) {
    const double zero[3] = {0, 0, 0}, f_d[3] = {0, 0, 20}, contact[3] = {0, 0, 5};
    const double r_ee[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1};
    FaacController *c = (FaacController *)&failures; /* must be overwritten with NULL */
    double x_c[3], held[3];
    uint32_t abi = 0;

    CHECK(faac_abi_version(&abi) == FAAC_STATUS_OK && abi == FAAC_ABI_VERSION, "abi %" PRIu32, abi);
    CHECK(faac_controller_new("no_such_variant", zero, r_ee, &c) == FAAC_STATUS_UNKNOWN_VARIANT, "unknown");
    CHECK(c == NULL, "a failed create leaves NULL");
    CHECK(faac_controller_new("fa\xff", zero, r_ee, &c) == FAAC_STATUS_INVALID_UTF8, "utf-8");
    CHECK(faac_controller_new(NULL, zero, r_ee, &c) == FAAC_STATUS_NULL_POINTER, "null name");
    CHECK(faac_controller_new("faac", zero, r_ee, NULL) == FAAC_STATUS_NULL_POINTER, "null out");
    CHECK(faac_controller_step(NULL, zero, zero, f_d, zero, r_ee, x_c) == FAAC_STATUS_NULL_POINTER, "null c");
    CHECK(faac_controller_new("faac", zero, r_ee, &c) == FAAC_STATUS_OK && c != NULL, "create faac");
    for (int k = 0; k < 20; k++) faac_controller_step(c, contact, zero, f_d, zero, r_ee, x_c);
    memcpy(held, x_c, sizeof held);
    double nan_force[3] = {0, 0, 5};
    nan_force[1] = strtod("nan", NULL);
    CHECK(faac_controller_step(c, nan_force, zero, f_d, zero, r_ee, x_c) == FAAC_STATUS_NON_FINITE_INPUT, "nan");
    CHECK(memcmp(held, x_c, sizeof held) == 0, "a refused step writes the held command");
    FaacState st;
    CHECK(faac_controller_state(c, &st) == FAAC_STATUS_OK && !st.valid, "state after a refused step");
    CHECK(faac_controller_step(c, contact, zero, f_d, zero, r_ee, NULL) == FAAC_STATUS_NULL_POINTER, "null x_c");
    double ts = 0;
    CHECK(faac_controller_sample_time(c, &ts) == FAAC_STATUS_OK && ts > 0, "sample time");
    CHECK(faac_controller_reset(c, zero, r_ee) == FAAC_STATUS_OK, "reset");
    CHECK(faac_controller_state(c, &st) == FAAC_STATUS_OK && st.valid && st.x_c[2] == 0, "state after reset");
    CHECK(faac_controller_free(c) == FAAC_STATUS_OK && faac_controller_free(NULL) == FAAC_STATUS_OK, "free");

    size_t n = 0;
    const char *name = NULL;
    double y = 0;
    FaacMapInfo info;
    CHECK(faac_map_count(&n) == FAAC_STATUS_OK && n == 3, "three maps");
    CHECK(faac_map_name(n, &name) == FAAC_STATUS_INDEX_OUT_OF_RANGE, "index");
    CHECK(faac_map_eval("nope", 0, 0, &y) == FAAC_STATUS_UNKNOWN_MAP, "unknown map");
    CHECK(faac_map_info("mafm", &info) == FAAC_STATUS_OK && strcmp(info.inputs[0], "fe") == 0, "info");
    CHECK(faac_map_eval("mafm", 0, 0, &y) == FAAC_STATUS_OK && y == y, "mafm(0, 0)");
    CHECK(faac_map_eval("mafm", strtod("nan", NULL), 0, &y) == FAAC_STATUS_OK && y != y, "NaN in, NaN out");
    CHECK(strcmp(faac_status_message(12345), "unknown status code") == 0, "unknown code");
    CHECK(faac_variant_count(&n) == FAAC_STATUS_OK && n > 0, "variants");
    printf("  variants:");
    for (size_t i = 0; i < n; i++) {
        faac_variant_name(i, &name);
        printf(" %s", name);
    }
    printf("\n");
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s FIXTURE\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "r");
    if (f == NULL) {
        perror(argv[1]);
        return 2;
    }
    printf("libfaac C test (ABI %u), fixture %s\n", (unsigned)FAAC_ABI_VERSION, argv[1]);
    long differ = 0;
    long values = replay(f, &differ);
    fclose(f);
    error_paths();
    printf("%ld of %ld values bit-identical to the Rust simulation; %d checks, %d failed\n", values - differ, values,
           checks, failures);
    return failures == 0 && differ == 0 && values > 0 ? 0 : 1;
}
