/* observe_csv: the vibration observer over a `time,value` CSV on stdin, in plain C99.
 *
 *     make && ./observe_csv wide_window=0.25 narrow_window=0.03 sample_period=0.002 \
 *         scale=20 rise_limit=12.5 fall_limit=0.5 v_min=17 v_max=34 eta_min=0.02 < log.csv
 *
 * prints `time,value,index_raw,index,eta`, one row a sample, with %.17g: the numbers
 * `vibtool analyze` writes for the same log (its tuning file's field names are the keys;
 * saturation=, rise_limit= and fall_limit= are off unless given, min_amplitude=0 is off;
 * limit_unit= per-second (default), per-sample, scaled or relative, as docs/rate-limits.md).
 * It is built from vibtool's own kernel source (../../vibtool/observer/csrc), not a copy.
 * Exit status 2 and one line on stderr for a bad argument or a bad row.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vibtool_observer.h"

static const char *const KEYS[] = {"wide_window", "narrow_window", "sample_period", "scale",
                                   "rise_limit",  "fall_limit",    "saturation",    "v_min",
                                   "v_max",       "eta_min",       "min_amplitude"};
enum { WIDE, NARROW, PERIOD, SCALE, RISE, FALL, SAT, VMIN, VMAX, ETAMIN, MINAMP, NKEYS };
static const char *const UNITS[] = {"per-second", "per-sample", "scaled", "relative"};
enum { PER_SECOND, PER_SAMPLE, SCALED, RELATIVE };

static int fail(const char *what, const char *detail) {
    fprintf(stderr, "Error: %s%s\n", what, detail);
    return 2;
}

/* a whole field as a double: digits up to `stop` (',' or end of line), nothing else */
static int number(const char *text, char stop, double *out, const char **rest) {
    char *end;
    *out = strtod(text, &end);
    if (end == text) return 0;
    while (*end == ' ' || (stop != ',' && (*end == '\r' || *end == '\n'))) end++;
    if (stop == ',' ? *end != ',' : *end != '\0') return 0;
    if (rest) *rest = end + 1;
    return 1;
}

/* the rows of stdin through the observer, one step each; the exit status */
static int observe_rows(vib_observer *obs) {
    char line[4096];
    long row = 1;
    if (!fgets(line, sizeof line, stdin)) return fail("no header line on stdin", "");
    puts("time,value,index_raw,index,eta");
    while (fgets(line, sizeof line, stdin)) {
        double t, y;
        const char *rest;
        vib_output out;
        int status;
        row++;
        if (line[0] == '\n' || (line[0] == '\r' && line[1] == '\n')) continue;
        if (strchr(line, '\n') == NULL && !feof(stdin)) return fail("line too long", "");
        if (!number(line, ',', &t, &rest) || !number(rest, '\0', &y, NULL)) {
            fprintf(stderr, "Error: line %ld is not time,value\n", row);
            return 2;
        }
        status = vib_step(obs, t, y, &out);
        if (status != VIB_OK) {
            fprintf(stderr, "Error: line %ld: %s\n", row,
                    status == VIB_BAD_TIME ? "times must be finite and strictly increase"
                                           : "the value is not finite");
            return 2;
        }
        printf("%.17g,%.17g,%.17g,%.17g,%.17g\n", t, y, out.index_raw, out.index, out.eta);
    }
    return 0;
}

int main(int argc, char **argv) {
    /* ObserverConfig's defaults; NAN: required; INFINITY: off */
    double v[NKEYS] = {NAN, NAN, NAN, 20.0, INFINITY, INFINITY, INFINITY, 10.0, 30.0, 0.02, 0.0};
    int64_t h, w;
    size_t bytes;
    double *memory;
    vib_observer *obs;
    vib_params p;
    int i, k, status, unit = 0;
    for (i = 1; i < argc; i++) {
        const char *eq = strchr(argv[i], '=');
        if (eq && eq - argv[i] == 10 && strncmp(argv[i], "limit_unit", 10) == 0) {
            for (unit = 0; unit < 4; unit++)
                if (strcmp(eq + 1, UNITS[unit]) == 0) break;
            if (unit == 4)
                return fail("limit_unit is per-second, per-sample, scaled or relative; got ",
                            argv[i]);
            continue;
        }
        for (k = 0; k < NKEYS; k++)
            if (eq && strlen(KEYS[k]) == (size_t)(eq - argv[i]) &&
                strncmp(argv[i], KEYS[k], (size_t)(eq - argv[i])) == 0)
                break;
        if (k == NKEYS)
            return fail("arguments are key=value with keys wide_window narrow_window "
                        "sample_period scale rise_limit fall_limit saturation v_min v_max "
                        "eta_min min_amplitude limit_unit; got ", argv[i]);
        if (!number(eq + 1, '\0', &v[k], NULL) || !isfinite(v[k]))
            return fail("not a finite number: ", argv[i]);
    }
    for (k = 0; k < 3; k++)
        if (isnan(v[k])) return fail("missing ", KEYS[k]);
    if (!(v[WIDE] > v[NARROW] && v[NARROW] > 0 && v[SCALE] > 0 && v[RISE] >= 0 &&
          v[FALL] >= 0 && v[SAT] > 0 && v[VMIN] < v[VMAX] && v[ETAMIN] >= 0 &&
          v[ETAMIN] <= 1 && v[MINAMP] >= 0))
        return fail("parameters out of range (see vibtool's ObserverConfig)", "");
    if (vib_windows(v[WIDE], v[NARROW], v[PERIOD], &h, &w) != VIB_OK)
        return fail("the windows do not fit sample_period", "");
    /* the kernel's parameters, as vibtool.observer.offline.kernel_params makes them */
    p.scale = v[SCALE];
    p.saturation = v[SAT];
    if (unit == SCALED) { /* lambda index units per second: index units per second first */
        v[RISE] = v[RISE] * v[SCALE];
        v[FALL] = v[FALL] * v[SCALE];
    }
    p.rise_step = unit == PER_SAMPLE ? v[RISE] : v[RISE] * v[PERIOD];
    p.fall_step = unit == PER_SAMPLE ? v[FALL] : v[FALL] * v[PERIOD];
    p.relative = unit == RELATIVE;
    p.v_min = v[VMIN];
    p.v_max = v[VMAX];
    p.eta_min = v[ETAMIN];
    p.min_amplitude = v[MINAMP];
    bytes = vib_size(h, w);
    memory = bytes ? (double *)malloc(bytes) : NULL; /* once, before the loop */
    obs = memory ? vib_init(memory, bytes, h, w, &p) : NULL;
    if (obs == NULL) return fail("no memory for the windows", "");
    status = observe_rows(obs);
    free(memory);
    return status;
}
