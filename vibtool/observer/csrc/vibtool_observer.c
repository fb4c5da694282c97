/* The vibration observer's step in C99: see vibtool_observer.h for the API.
 *
 * This is tests/kernel_reference.py (the readable reference, which the tests hold this file
 * to, bit for bit) line for line: the same IEEE double operations in the same order, so a
 * controller running this step, `vibtool analyze` and StreamingObserver give the same bits.
 * That holds only if the compiler keeps each operation as written, so build it with
 *
 *     -O2 -ffp-contract=off        and never -ffast-math (or -Ofast)
 *
 * -ffp-contract=off: GCC's default (in GNU C mode) fuses a * b + c into one FMA where the
 * target has one (aarch64, x86 with -mfma), which rounds once instead of twice and changes
 * the last bit of `scale * (suf + backsum)` style sums. Fast-math reassociates the sums and
 * drops the NaN tests the step's input check relies on. Both are refused below where the
 * compiler says so; FLT_EVAL_METHOD != 0 (x87 without -mfpmath=sse) would round through
 * 80-bit registers, so it is refused too.
 *
 * Algorithm (per sample n, O(1) amortised; kernel_reference.py's docstring says it at length):
 * monotonic deques give the max and min of y[n-2h .. n], deciding sample k = n - h; a new
 * extremum forms a pair with the previous one, whose term |dy| / dt (0 inside the amplitude
 * deadband) is queued; pairs whose first extremum is older than n - w leave; the queue's sum
 * is kept with two stacks (suffix sums in front, a running sum behind) so nothing is ever
 * subtracted; then saturation, the rate limiter and eta. Every ring index is masked with a
 * power-of-two capacity, so no index leaves its array whatever the state holds.
 */
#include "vibtool_observer.h"

#include <float.h>
#include <math.h>
#include <string.h>

#if defined(__FAST_MATH__)
#error "vibtool_observer.c must not be built with -ffast-math: it changes the results' bits"
#endif
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD > 0
#error "vibtool_observer.c needs double arithmetic in double (on x86: -msse2 -mfpmath=sse)"
#endif
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF /* GCC ignores the pragma: it takes -ffp-contract=off */
#endif

#define HALF_TOLERANCE 1e-9             /* windows.py's: k + 0.5 within 1e-9 relative */
#define WINDOW_LIMIT ((int64_t)1 << 48) /* beyond any memory, far from overflow */
#define COUNT_LIMIT ((int64_t)1 << 62)  /* counters of a valid state stay below */

static int64_t pow2_at_least(int64_t n) {
    int64_t c = 1;
    while (c < n) c <<= 1;
    return c;
}

/* whether cap is the power of two pow2_at_least(n) gives, without the loop */
static int least_pow2(int64_t cap, int64_t n) {
    return cap >= 1 && (cap & (cap - 1)) == 0 && cap >= n && (cap == 1 || cap / 2 < n);
}

/* The rings after the fixed part, entries side by side (kernel_reference.py keeps them as separate
 * arrays; the values and their order are the same): fewer base pointers for the loop to
 * hold in registers. A ring of the narrow window's capacity of samples, the max and the min
 * deques, then the pair queue of the wide window's. */
typedef struct sample { double t, y; } sample;
typedef struct entry { int64_t n; double y; } entry;
typedef struct pair { double d, suf; int64_t first; } pair;

size_t vib_size(int64_t h, int64_t w) {
    uint64_t words;
    if (h < 0 || w < 0 || h > WINDOW_LIMIT || w > WINDOW_LIMIT) return 0;
    words = 6 * (uint64_t)pow2_at_least(2 * h + 1) + 3 * (uint64_t)pow2_at_least(w + 1);
    if (words > (SIZE_MAX - sizeof(vib_observer)) / 8) return 0;
    return sizeof(vib_observer) + 8 * (size_t)words;
}

vib_observer *vib_init(void *memory, size_t bytes, int64_t h, int64_t w, const vib_params *p) {
    vib_observer *s = (vib_observer *)memory;
    size_t need = vib_size(h, w);
    if (need == 0 || bytes < need || memory == NULL || (uintptr_t)memory % sizeof(double) != 0)
        return NULL;
    memset(memory, 0, need);
    s->layout = VIB_LAYOUT;
    s->h = h;
    s->w = w;
    s->ring_mask = pow2_at_least(2 * h + 1) - 1;
    s->pair_mask = pow2_at_least(w + 1) - 1;
    s->last_time = -INFINITY;
    s->params = *p;
    return s;
}

int vib_valid(const void *memory, size_t bytes) {
    const vib_observer *s = (const vib_observer *)memory;
    int64_t rcap, pcap;
    if (memory == NULL || (uintptr_t)memory % sizeof(double) != 0 || bytes < sizeof *s) return 0;
    rcap = s->ring_mask + 1;
    pcap = s->pair_mask + 1;
    return s->layout == VIB_LAYOUT && vib_size(s->h, s->w) == bytes &&
           least_pow2(rcap, 2 * s->h + 1) && least_pow2(pcap, s->w + 1) && s->n >= 0 &&
           s->n < COUNT_LIMIT && s->maxh >= 0 && s->maxh <= s->maxt && s->maxt - s->maxh <= rcap &&
           s->maxt < COUNT_LIMIT && s->minh >= 0 && s->minh <= s->mint &&
           s->mint - s->minh <= rcap && s->mint < COUNT_LIMIT && s->head >= 0 &&
           s->head <= s->mid && s->mid <= s->tail && s->tail - s->head <= pcap &&
           s->tail < COUNT_LIMIT && s->lastk >= 0 && s->lastk <= s->n &&
           (s->havelast == 0 || s->havelast == 1);
}

/* kernel_reference.py's observe_loop: the state in locals for the loop, stored back at the end */
static size_t advance(vib_observer *s, const double *t, const double *y, size_t count,
                      double *out_raw, double *out_index, double *out_eta, int8_t *out_kind) {
    const vib_params p = s->params;
    const int64_t h = s->h, w = s->w, j = 2 * s->h + 1;
    const int64_t rmask = s->ring_mask, pmask = s->pair_mask;
    sample *ring = (sample *)(s + 1);
    entry *maxd = (entry *)(ring + rmask + 1), *mind = maxd + rmask + 1;
    pair *pairs = (pair *)(mind + rmask + 1);
    int64_t n = s->n, maxh = s->maxh, maxt = s->maxt, minh = s->minh, mint = s->mint;
    int64_t head = s->head, mid = s->mid, tail = s->tail, lastk = s->lastk;
    int64_t havelast = s->havelast, kind = s->kind;
    double backsum = s->backsum, lastt = s->lastt, lasty = s->lasty, v = s->v;
    double last_time = s->last_time;
    size_t i;
    for (i = 0; i < count; i++) {
        const double tn = t[i], yn = y[i];
        double raw, target, step, rise, fall, eta;
        int64_t k, slot;
        /* the input contract: times strictly increase and are finite, values finite
         * (x - x is 0 for a finite x and NaN for inf or NaN; one test for both) */
        if (!(tn > last_time) || (tn - tn) + (yn - yn) != 0.0) break;
        last_time = tn;
        slot = n & rmask;
        ring[slot].t = tn;
        ring[slot].y = yn;
        /* sliding max / min of y[n-2h .. n] */
        while (maxt > maxh && maxd[(maxt - 1) & rmask].y < yn) maxt -= 1;
        maxd[maxt & rmask].n = n;
        maxd[maxt & rmask].y = yn;
        maxt += 1;
        if (maxd[maxh & rmask].n <= n - j) maxh += 1;
        while (mint > minh && mind[(mint - 1) & rmask].y > yn) mint -= 1;
        mind[mint & rmask].n = n;
        mind[mint & rmask].y = yn;
        mint += 1;
        if (mind[minh & rmask].n <= n - j) minh += 1;
        kind = 0;
        k = n - h;
        if (k >= h) {
            const double yk = ring[k & rmask].y;
            const int is_max = yk == maxd[maxh & rmask].y;
            const int is_min = yk == mind[minh & rmask].y;
            if (is_max != is_min) {
                const double tk = ring[k & rmask].t;
                kind = is_max ? 1 : -1;
                if (havelast == 1 && lastk >= n - w) {
                    const double dy = fabs(yk - lasty);
                    const double d = dy < p.min_amplitude ? 0.0 : dy / (tk - lastt);
                    pairs[tail & pmask].d = d;
                    pairs[tail & pmask].first = lastk;
                    tail += 1;
                    backsum = backsum + d;
                }
                lastk = k;
                lastt = tk;
                lasty = yk;
                havelast = 1;
            }
        }
        out_kind[i] = (int8_t)kind;
        /* pairs whose first extremum left the wide window */
        while (head < tail && pairs[head & pmask].first < n - w) {
            if (head == mid) {
                /* front stack empty: turn the back part into suffix sums */
                double acc = pairs[(tail - 1) & pmask].d;
                int64_t q;
                pairs[(tail - 1) & pmask].suf = acc;
                for (q = tail - 2; q >= mid; q--) {
                    acc = pairs[q & pmask].d + acc;
                    pairs[q & pmask].suf = acc;
                }
                mid = tail;
                backsum = 0.0;
            }
            head += 1;
        }
        if (head == tail)
            raw = 0.0;
        else if (head == mid)
            raw = p.scale * backsum;
        else
            raw = p.scale * (pairs[head & pmask].suf + backsum);
        out_raw[i] = raw;
        target = raw < p.saturation ? raw : p.saturation;
        step = target - v;
        rise = p.rise_step;
        fall = p.fall_step;
        if (p.relative) {
            /* a NaN product (inf * 0) fails both tests below: the index takes its target */
            const double ref = target > v ? target : v;
            rise = rise * ref;
            fall = fall * ref;
        }
        if (step > rise)
            v = v + rise;
        else if (step < -fall)
            v = v - fall;
        else
            v = target;
        out_index[i] = v;
        /* control ratio, eqs. 12-13 */
        if (v <= p.v_min)
            eta = 1.0;
        else if (v >= p.v_max)
            eta = 0.0;
        else
            eta = (p.v_max - v) / (p.v_max - p.v_min);
        if (eta < p.eta_min) eta = p.eta_min;
        out_eta[i] = eta;
        n += 1;
    }
    s->n = n;
    s->maxh = maxh;
    s->maxt = maxt;
    s->minh = minh;
    s->mint = mint;
    s->head = head;
    s->mid = mid;
    s->tail = tail;
    s->lastk = lastk;
    s->havelast = havelast;
    s->kind = kind;
    s->backsum = backsum;
    s->lastt = lastt;
    s->lasty = lasty;
    s->v = v;
    s->last_time = last_time;
    return i;
}

size_t vib_run(vib_observer *obs, const double *t, const double *y, size_t n, double *index_raw,
               double *index, double *eta, int8_t *kind) {
    return advance(obs, t, y, n, index_raw, index, eta, kind);
}

int vib_step(vib_observer *obs, double t, double y, vib_output *out) {
    int8_t kind;
    if (advance(obs, &t, &y, 1, &out->index_raw, &out->index, &out->eta, &kind) == 1) {
        out->kind = kind;
        return VIB_OK;
    }
    return (!(t > obs->last_time) || t - t != 0.0) ? VIB_BAD_TIME : VIB_BAD_VALUE;
}

size_t vib_recent(const vib_observer *obs, size_t m, double *t, double *y) {
    const int64_t cap = obs->ring_mask + 1;
    const sample *ring = (const sample *)(obs + 1);
    int64_t count = (int64_t)(m < (size_t)cap ? m : (size_t)cap), i;
    if (count > obs->n) count = obs->n;
    for (i = 0; i < count; i++) {
        const int64_t slot = (obs->n - count + i) & obs->ring_mask;
        t[i] = ring[slot].t;
        y[i] = ring[slot].y;
    }
    return (size_t)count;
}

/* windows.py's round_half_up of duration / per, refusing what no count can hold */
static int samples(double duration, double per, int64_t *out) {
    const double x = duration / per;
    double f;
    if (!isfinite(x) || fabs(x) > (double)WINDOW_LIMIT) return VIB_BAD_WINDOW;
    f = floor(x);
    *out = fabs(x - (f + 0.5)) <= HALF_TOLERANCE * fabs(x) ? (int64_t)f + 1 : (int64_t)floor(x + 0.5);
    return VIB_OK;
}

int vib_windows(double wide_window, double narrow_window, double sample_period, int64_t *h,
                int64_t *w) {
    if (!(sample_period > 0.0 && isfinite(sample_period))) return VIB_BAD_WINDOW;
    if (samples(narrow_window, 2.0 * sample_period, h) != VIB_OK || *h < 1) return VIB_BAD_WINDOW;
    if (samples(wide_window, sample_period, w) != VIB_OK || *w <= *h) return VIB_BAD_WINDOW;
    return VIB_OK;
}
