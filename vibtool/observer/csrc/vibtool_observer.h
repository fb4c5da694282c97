/* The vibration observer of Lecours, Otis and Belzile (Mechatronics, 2016) as one step in C99.
 *
 * One call per sample: the extrema of the narrow window, the index of the wide window (eq. 6),
 * saturation, the rate limiter and the control ratio eta (eqs. 12-13). The state, ring buffers
 * included, lives in memory the caller provides, of vib_size(h, w) bytes; nothing is allocated,
 * there are no globals, and a step costs O(1) amortised. The results are bit for bit those of
 * vibtool (the Python package built from the same source): see vibtool_observer.c for why.
 *
 * Usage (C or C++; INFINITY is from <math.h>):
 *
 *     int64_t h, w;
 *     vib_windows(0.25, 0.03, 0.002, &h, &w);          // T_w, T_n, T_s (s) -> samples
 *     vib_params p = {20.0, INFINITY, 12.5 * 0.002, 0.5 * 0.002, 17.0, 34.0, 0.02, 0.0, 0};
 *     static double memory[1024];      // 8 KiB; vib_size(8, 125) is 4848 bytes (or malloc once)
 *     vib_observer *obs = vib_init(memory, sizeof memory, h, w, &p);
 *     vib_output out;
 *     if (vib_step(obs, t, force, &out) == VIB_OK) gain = out.eta * nominal_gain;
 *
 * The header is C99 and C++ (extern "C"); the memory must be aligned for double.
 */
#ifndef VIBTOOL_OBSERVER_H
#define VIBTOOL_OBSERVER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* vib_step's and vib_windows's answers */
#define VIB_OK 0
#define VIB_BAD_TIME 1  /* t not finite, or not after the previous sample's time */
#define VIB_BAD_VALUE 2 /* y not finite (NaN or infinite) */
#define VIB_BAD_WINDOW 3

/* The observer's parameters, in the kernel's units (per sample, not per second). */
typedef struct vib_params {
    double scale;         /* lambda: index units per (signal unit per second) */
    double saturation;    /* V_sat, the raw index is clipped to it; INFINITY: off */
    double rise_step;     /* L_r * T_s, the index's largest rise in one sample; INFINITY: off */
    double fall_step;     /* L_f * T_s, its largest fall in one sample; INFINITY: off */
    double v_min;         /* eta is 1 at or below it */
    double v_max;         /* eta is eta_min at or above it */
    double eta_min;       /* the smallest eta, in [0, 1] */
    double min_amplitude; /* deadband: a pair of extrema with |dy| < it adds 0; 0: off (paper) */
    int relative;         /* 0: the steps are index units (the paper, as Simulink's Rate Limiter);
                           * 1: fractions of the larger of the index and its target (rate-limits.md) */
} vib_params;

/* The state's fixed part (read-only for the caller); the ring buffers follow it in memory. */
typedef struct vib_observer {
    int64_t layout;      /* VIB_LAYOUT: marks memory vib_init set up */
    int64_t h, w;        /* half the narrow window and the wide window, in samples */
    int64_t ring_mask;   /* ring capacity - 1 (a power of two > 2h) */
    int64_t pair_mask;   /* pair queue capacity - 1 (a power of two > w) */
    int64_t n;           /* samples seen */
    int64_t maxh, maxt;  /* monotonic deque of the narrow window's maximum: head, tail */
    int64_t minh, mint;  /* and of its minimum */
    int64_t head, mid, tail; /* pair queue: [head, mid) front stack, [mid, tail) back */
    int64_t lastk;       /* the last extremum's sample number */
    int64_t havelast;    /* 1 once there is one */
    int64_t kind;        /* kind of sample n - 1 - h, decided by the last step: 1, -1, 0 */
    double backsum;      /* sum of the back part of the pair queue */
    double lastt, lasty; /* the last extremum's time and value */
    double v;            /* the index (rate-limited), V_{n-1} */
    double last_time;    /* the last sample's time (-INFINITY before the first) */
    vib_params params;
} vib_observer;

/* One step's results. */
typedef struct vib_output {
    double index_raw; /* the raw index at this sample (eq. 6, times scale) */
    double index;     /* after saturation and the rate limiter */
    double eta;       /* the control ratio (eqs. 12-13) */
    int kind;         /* kind of sample n - h, decided now: 1 maximum, -1 minimum, 0 neither */
} vib_output;

#define VIB_LAYOUT 0x5642534f30303032LL /* "VBSO0002" */

/* Bytes of state for windows h, w >= 0 (0 if they are negative or too large to hold). */
size_t vib_size(int64_t h, int64_t w);

/* Set up `memory` (bytes >= vib_size(h, w), aligned for double) as a fresh observer;
 * NULL if it is too small, misaligned or the windows are out of range. */
vib_observer *vib_init(void *memory, size_t bytes, int64_t h, int64_t w, const vib_params *p);

/* Whether `memory` holds a consistent state of exactly `bytes` bytes (for state that
 * crossed a process or a file boundary; a state vib_init set up always is). */
int vib_valid(const void *memory, size_t bytes);

/* Advance by one sample; VIB_OK, or VIB_BAD_TIME / VIB_BAD_VALUE (then nothing changed). */
int vib_step(vib_observer *obs, double t, double y, vib_output *out);

/* Advance by n samples, writing each one's results (every array has room for n, none
 * overlaps another or the state); returns the samples done: n, or the number of the first
 * rejected one (neither it nor any after it is done). */
size_t vib_run(vib_observer *obs, const double *t, const double *y, size_t n, double *index_raw,
               double *index, double *eta, int8_t *kind);

/* Copy the last min(m, n, ring capacity >= 2h + 1) samples' times and values, oldest
 * first; returns how many. */
size_t vib_recent(const vib_observer *obs, size_t m, double *t, double *y);

/* Window sizes in samples as vibtool rounds them: h = round(T_n / (2 T_s)),
 * w = round(T_w / T_s), halves (within 1e-9 relative) up; VIB_BAD_WINDOW unless
 * T_s > 0, h >= 1 and w > h. */
int vib_windows(double wide_window, double narrow_window, double sample_period, int64_t *h,
                int64_t *w);

#ifdef __cplusplus
}
#endif

#endif
