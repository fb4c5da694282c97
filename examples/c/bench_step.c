/* bench_step: what one vib_step costs, in nanoseconds, against a 1 kHz loop's 1 ms budget.
 *
 *     make bench_step && ./bench_step [samples=10000000]
 *
 * The slider's tuning at 500 Hz (h = 8, w = 125) over a slow motion with 12 Hz bursts and
 * noise (a deterministic generator, so every run steps the same samples), one vib_step a
 * sample, timed in CPU time (CLOCK_PROCESS_CPUTIME_ID: a shared machine's other work does not
 * count). Prints ns/step (the best of three passes).
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "vibtool_observer.h"

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts); /* CPU time: what a real-time thread spends */
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv) {
    const double ts = 0.002, pi = 3.14159265358979323846;
    long n = argc > 1 && strncmp(argv[1], "samples=", 8) == 0 ? atol(argv[1] + 8) : 10000000;
    const vib_params p = {20.0, INFINITY, 12.5 * ts, 0.5 * ts, 17.0, 34.0, 0.02, 0.0, 0};
    double best = INFINITY, sink = 0.0, *y, *memory;
    unsigned long seed = 1;
    int64_t h, w;
    long i;
    int pass;
    if (n < 1 || vib_windows(0.25, 0.03, ts, &h, &w) != VIB_OK) return 2;
    y = (double *)malloc((size_t)n * sizeof *y);
    memory = (double *)malloc(vib_size(h, w));
    if (y == NULL || memory == NULL) return 2;
    for (i = 0; i < n; i++) {
        const double t = (double)i * ts;
        seed = seed * 6364136223846793005UL + 1442695040888963407UL;
        y[i] = 0.2 * sin(2 * pi * 0.4 * t) +
               (sin(2 * pi * 0.05 * t) > 0.5) * 0.05 * sin(2 * pi * 12 * t) +
               0.002 * ((double)(seed >> 11) / 9007199254740992.0 - 0.5);
    }
    for (pass = 0; pass < 3; pass++) {
        vib_observer *obs = vib_init(memory, vib_size(h, w), h, w, &p);
        vib_output out;
        double start = now(), took;
        for (i = 0; i < n; i++) {
            vib_step(obs, (double)i * ts, y[i], &out);
            sink += out.eta;
        }
        took = now() - start;
        if (took < best) best = took;
    }
    printf("%.1f ns/step over %ld samples (h = %lld, w = %lld; checksum %.6g)\n", 1e9 * best / n,
           n, (long long)h, (long long)w, sink);
    free(y);
    free(memory);
    return 0;
}
