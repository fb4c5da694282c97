/* _vibtool_observer: the C observer step (vibtool_observer.c) over Python buffers.
 *
 * Glue only: the state is any writable buffer (vibtool uses a bytearray, which pickles and
 * copies as bytes) checked with vib_valid before each use, so no Python object can make the
 * step index outside its memory; arrays are C-contiguous buffers of float64 ('d') or int8
 * ('b') (numpy arrays). vibtool/observer/kernel.py is the Python side. And csv_rows, the
 * text of the CSV writers' float rows (vibtool/outputs/writers.py), at the end.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "vibtool_observer.h"

static int arity(const char *name, Py_ssize_t nargs, Py_ssize_t want) {
    if (nargs == want) return 1;
    PyErr_Format(PyExc_TypeError, "%s() takes %zd arguments (%zd given)", name, want, nargs);
    return 0;
}

static int state_view(PyObject *obj, Py_buffer *view) {
    if (PyObject_GetBuffer(obj, view, PyBUF_WRITABLE) < 0) return -1;
    if (!vib_valid(view->buf, (size_t)view->len)) {
        PyBuffer_Release(view);
        PyErr_SetString(PyExc_ValueError, "not an observer state (vib_valid refused it)");
        return -1;
    }
    return 0;
}

/* a C-contiguous 1-D buffer of `format` items, at least `len` of them (len < 0: any) */
static int array_view(PyObject *obj, Py_buffer *view, int flags, const char *format,
                      Py_ssize_t len) {
    if (PyObject_GetBuffer(obj, view, flags | PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return -1;
    if (view->ndim != 1 || view->format == NULL || strcmp(view->format, format) != 0 ||
        (len >= 0 && view->shape[0] < len)) {
        PyBuffer_Release(view);
        PyErr_Format(PyExc_ValueError, "need a 1-D array of '%s' items of length >= %zd", format,
                     len);
        return -1;
    }
    return 0;
}

static PyObject *py_size(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    long long h, w;
    size_t bytes;
    if (!arity("size", nargs, 2)) return NULL;
    h = PyLong_AsLongLong(args[0]);
    w = PyLong_AsLongLong(args[1]);
    if (PyErr_Occurred()) return NULL;
    bytes = vib_size((int64_t)h, (int64_t)w);
    if (bytes == 0) return PyErr_Format(PyExc_ValueError, "windows h=%lld, w=%lld", h, w);
    return PyLong_FromSize_t(bytes);
}

static PyObject *py_init(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    double p[9];
    long long h, w;
    vib_params params;
    Py_buffer view;
    vib_observer *s;
    int i;
    if (!arity("init", nargs, 12)) return NULL;
    h = PyLong_AsLongLong(args[1]);
    w = PyLong_AsLongLong(args[2]);
    for (i = 0; i < 9; i++) p[i] = PyFloat_AsDouble(args[3 + i]);
    if (PyErr_Occurred()) return NULL;
    params.scale = p[0];
    params.saturation = p[1];
    params.rise_step = p[2];
    params.fall_step = p[3];
    params.v_min = p[4];
    params.v_max = p[5];
    params.eta_min = p[6];
    params.min_amplitude = p[7];
    params.relative = p[8] != 0.0;
    if (PyObject_GetBuffer(args[0], &view, PyBUF_WRITABLE) < 0) return NULL;
    s = (size_t)view.len == vib_size((int64_t)h, (int64_t)w)
            ? vib_init(view.buf, (size_t)view.len, (int64_t)h, (int64_t)w, &params)
            : NULL;
    PyBuffer_Release(&view);
    if (s == NULL) return PyErr_Format(PyExc_ValueError, "state memory for h=%lld, w=%lld", h, w);
    Py_RETURN_NONE;
}

static PyObject *py_step(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    Py_buffer view;
    vib_output out;
    PyObject *result;
    double t, y;
    int status;
    if (!arity("step", nargs, 3)) return NULL;
    t = PyFloat_AsDouble(args[1]);
    if (t == -1.0 && PyErr_Occurred()) return NULL;
    y = PyFloat_AsDouble(args[2]);
    if (y == -1.0 && PyErr_Occurred()) return NULL;
    if (state_view(args[0], &view) < 0) return NULL;
    status = vib_step((vib_observer *)view.buf, t, y, &out);
    PyBuffer_Release(&view);
    if (status != VIB_OK) Py_RETURN_NONE; /* the caller words the error */
    result = PyTuple_New(3);                /* not Py_BuildValue: this is the per-sample path */
    if (result == NULL) return NULL;
    PyTuple_SET_ITEM(result, 0, PyFloat_FromDouble(out.index_raw));
    PyTuple_SET_ITEM(result, 1, PyFloat_FromDouble(out.index));
    PyTuple_SET_ITEM(result, 2, PyFloat_FromDouble(out.eta));
    if (!PyTuple_GET_ITEM(result, 0) || !PyTuple_GET_ITEM(result, 1) || !PyTuple_GET_ITEM(result, 2)) {
        Py_DECREF(result);
        return NULL;
    }
    return result;
}

static PyObject *py_run(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    Py_buffer v[7];
    Py_ssize_t n, k, got = 0;
    size_t done = 0;
    if (!arity("run", nargs, 7)) return NULL;
    if (state_view(args[0], &v[0]) < 0) return NULL;
    got = 1;
    if (array_view(args[1], &v[1], PyBUF_SIMPLE, "d", -1) < 0) goto done;
    got = 2;
    n = v[1].shape[0];
    for (k = 2; k < 7; k++, got++)
        if (array_view(args[k], &v[k], k == 2 ? PyBUF_SIMPLE : PyBUF_WRITABLE, k == 6 ? "b" : "d",
                       n) < 0)
            goto done;
    Py_BEGIN_ALLOW_THREADS;
    done = vib_run((vib_observer *)v[0].buf, (const double *)v[1].buf, (const double *)v[2].buf,
                   (size_t)n, (double *)v[3].buf, (double *)v[4].buf, (double *)v[5].buf,
                   (int8_t *)v[6].buf);
    Py_END_ALLOW_THREADS;
done:
    while (got > 0) PyBuffer_Release(&v[--got]);
    return PyErr_Occurred() ? NULL : PyLong_FromSize_t(done);
}

static PyObject *py_recent(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    Py_buffer s, t, y;
    size_t count = 0;
    if (!arity("recent", nargs, 3)) return NULL;
    if (state_view(args[0], &s) < 0) return NULL;
    if (array_view(args[1], &t, PyBUF_WRITABLE, "d", -1) == 0) {
        if (array_view(args[2], &y, PyBUF_WRITABLE, "d", t.shape[0]) == 0) {
            count = vib_recent((const vib_observer *)s.buf, (size_t)t.shape[0], (double *)t.buf,
                               (double *)y.buf);
            PyBuffer_Release(&y);
        }
        PyBuffer_Release(&t);
    }
    PyBuffer_Release(&s);
    return PyErr_Occurred() ? NULL : PyLong_FromSize_t(count);
}

static PyObject *py_header(PyObject *self, PyObject *state) {
    Py_buffer view;
    vib_observer s;
    if (state_view(state, &view) < 0) return NULL;
    memcpy(&s, view.buf, sizeof s);
    PyBuffer_Release(&view);
    return Py_BuildValue(
        "{sLsLsLsLsLsLsLsLsLsLsLsLsLsLsLsdsdsdsdsd}", "h", (long long)s.h, "w", (long long)s.w,
        "ring_mask", (long long)s.ring_mask, "pair_mask", (long long)s.pair_mask, "n",
        (long long)s.n, "maxh", (long long)s.maxh, "maxt", (long long)s.maxt, "minh",
        (long long)s.minh, "mint", (long long)s.mint, "head", (long long)s.head, "mid",
        (long long)s.mid, "tail", (long long)s.tail, "lastk", (long long)s.lastk, "havelast",
        (long long)s.havelast, "kind", (long long)s.kind, "backsum", s.backsum, "lastt", s.lastt,
        "lasty", s.lasty, "v", s.v, "last_time", s.last_time);
}

static PyObject *py_windows(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    double a[3];
    int64_t h, w;
    int i;
    if (!arity("windows", nargs, 3)) return NULL;
    for (i = 0; i < 3; i++) a[i] = PyFloat_AsDouble(args[i]);
    if (PyErr_Occurred()) return NULL;
    if (vib_windows(a[0], a[1], a[2], &h, &w) != VIB_OK) Py_RETURN_NONE;
    return Py_BuildValue("(LL)", (long long)h, (long long)w);
}


/* The CSV text of float64 columns, float.__repr__'s bytes ("%r" of each cell, joined by ',' and
 * '\n'), several times faster than PyOS_double_to_string: the shortest decimal that reads back as
 * the same double, the one nearest it when several (ties to an even last digit), found by the
 * Schubfach algorithm (R. Giulietti, "The Schubfach way to render doubles", 2020), written here
 * from the paper, then laid out as repr lays it out. tests/test_csv_out.py holds it to repr. */

enum { G_MIN = -292, G_MAX = 324, LIMBS = 42 };

/* For m in G_MIN..G_MAX: 10^m = beta 2^r with 2^125 <= beta < 2^126, and g = floor(beta) + 1
 * as its high and low 63 bits. Made exactly, once, from integers of 32-bit limbs. */
typedef struct {
    uint64_t g1, g0;
    int r;
} power_of_ten;
static power_of_ten powers[G_MAX - G_MIN + 1];
static int powers_made;

static int bit_length(const uint32_t *x) {
    int n = 32 * LIMBS;
    while (n > 0 && !(x[(n - 1) / 32] >> ((n - 1) % 32) & 1)) n--;
    return n;
}

static uint64_t bits_from(const uint32_t *x, int from, int count) {
    uint64_t out = 0;
    int i;
    for (i = count - 1; i >= 0; i--) {
        int at = from + i;
        out = out << 1 | (at >= 0 && at < 32 * LIMBS ? (x[at / 32] >> (at % 32)) & 1 : 0);
    }
    return out;
}

/* beta = floor(x / 2^shift) (shift < 0: x shifted up) for a power of ten held as x / 2^shift */
static void set_power(int m, const uint32_t *x, int shift, int r) {
    power_of_ten *p = &powers[m - G_MIN];
    uint64_t lo = bits_from(x, shift, 63) + 1, hi = bits_from(x, shift + 63, 63);
    p->g0 = lo & (((uint64_t)1 << 63) - 1);
    p->g1 = hi + (lo >> 63);
    p->r = r;
}

static void make_powers(void) {
    uint32_t x[LIMBS] = {1}, y[LIMBS] = {0};
    int lengths[G_MAX + 1], m, i;
    for (m = 0; m <= G_MAX; m++) { /* x = 10^m */
        uint64_t carry = 0;
        lengths[m] = bit_length(x);
        set_power(m, x, lengths[m] - 126, lengths[m] - 126);
        for (i = 0; i < LIMBS; i++, carry >>= 32) x[i] = (uint32_t)(carry += (uint64_t)x[i] * 10);
    }
    /* y = floor(2^top / 10^j): floors of floors are the floor of the whole quotient */
    y[LIMBS - 1] = 1u << 31;
    for (m = -1; m >= G_MIN; m--) {
        int top = 32 * LIMBS - 1, n = lengths[-m] + 125; /* beta = floor(2^n / 10^-m) */
        uint64_t rest = 0;
        for (i = LIMBS - 1; i >= 0; i--) {
            rest = rest << 32 | y[i];
            y[i] = (uint32_t)(rest / 10);
            rest %= 10;
        }
        set_power(m, y, top - n, -n);
    }
    powers_made = 1;
}

static uint64_t high64(uint64_t a, uint64_t b) {
#ifdef __SIZEOF_INT128__
    return (uint64_t)((unsigned __int128)a * b >> 64);
#else
    uint64_t a0 = a & 0xffffffffu, a1 = a >> 32, b0 = b & 0xffffffffu, b1 = b >> 32;
    uint64_t mid = (a0 * b0 >> 32) + (a0 * b1 & 0xffffffffu) + (a1 * b0 & 0xffffffffu);
    return a1 * b1 + (a0 * b1 >> 32) + (a1 * b0 >> 32) + (mid >> 32);
#endif
}

/* floor(g cp / 2^127), its lowest bit set when the quotient is not exact (round to odd) */
static uint64_t scaled(const power_of_ten *p, uint64_t cp) {
    uint64_t z = (p->g1 * cp >> 1) + high64(p->g0, cp);
    uint64_t low = z & (((uint64_t)1 << 63) - 1);
    return (high64(p->g1, cp) + (z >> 63)) | (low != 0);
}

/* v = c 2^q > 0 as digits * 10^exponent, the digits the shortest that round to v */
static uint64_t shortest(uint64_t c, int q, int *exponent) {
    const uint64_t c_min = (uint64_t)1 << 52;
    uint64_t out = c & 1, cb = c << 2, cbl, vb, vbl, vbr, s, t, s10, t10;
    const power_of_ten *p;
    int k, h;
    if (c != c_min || q == -1074) { /* the neighbours of v are equally far */
        cbl = cb - 2;
        k = (int)((int64_t)q * 661971961083 >> 41); /* floor(log10(2^q)) */
    } else {                                       /* the one below is half as far */
        cbl = cb - 1;
        k = (int)(((int64_t)q * 661971961083 - 274743187321) >> 41); /* floor(log10(2^q 3/4)) */
    }
    p = &powers[-k - G_MIN];
    h = q + p->r + 127;
    vb = scaled(p, cb << h); /* 4 v 10^-k, and the bounds of what rounds to v */
    vbl = scaled(p, cbl << h) + out;
    vbr = scaled(p, (cb + 2) << h) - out;
    s = vb >> 2;
    s10 = s / 10 * 10; /* one digit fewer: the rounding interval holds at most one of these */
    t10 = s10 + 10;
    if ((vbl <= s10 << 2) != ((t10 << 2) <= vbr)) {
        *exponent = k;
        return vbl <= s10 << 2 ? s10 : t10;
    }
    t = s + 1;
    *exponent = k;
    if ((vbl <= s << 2) != ((t << 2) <= vbr)) return vbl <= s << 2 ? s : t;
    if (vb < 4 * s + 2 || (vb == 4 * s + 2 && (s & 1) == 0)) return s; /* the nearest */
    return t;
}

static const char pairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

/* repr's text of x into text (at most 24 characters); its length */
static size_t double_repr(double x, char *text) {
    uint64_t bits, c, digits;
    int biased, q, exponent, n, point, i;
    char d[20], *at = text;
    memcpy(&bits, &x, sizeof bits);
    biased = (int)(bits >> 52 & 0x7ff);
    c = bits & ((((uint64_t)1) << 52) - 1);
    if (biased == 0x7ff) {
        if (c != 0) { /* repr says nan whatever its sign and payload */
            memcpy(text, "nan", 3);
            return 3;
        }
        if (bits >> 63) *at++ = '-';
        memcpy(at, "inf", 3);
        return (size_t)(at + 3 - text);
    }
    if (bits >> 63) *at++ = '-';
    if (biased == 0 && c == 0) {
        memcpy(at, "0.0", 3);
        return (size_t)(at + 3 - text);
    }
    q = biased ? biased - 1075 : -1074;
    if (biased) c |= (uint64_t)1 << 52;
    if (q < 0 && q > -53 && (c & ((((uint64_t)1) << -q) - 1)) == 0) { /* an integer */
        digits = c >> -q;
        exponent = 0;
    } else {
        digits = shortest(c, q, &exponent);
    }
    while (digits % 10 == 0) {
        digits /= 10;
        exponent++;
    }
    for (n = 0; digits >= 10; digits /= 100, n += 2) /* two digits a division */
        memcpy(d + 18 - n, pairs + 2 * (digits % 100), 2);
    if (digits) d[19 - n++] = (char)('0' + digits);
    point = exponent + n; /* repr's "decpt": the value is 0.d1d2... 10^point */
    if (point > -4 && point <= 16) {
        if (point <= 0) {
            memcpy(at, "0.", 2);
            at += 2;
            for (i = point; i < 0; i++) *at++ = '0';
            memcpy(at, d + 20 - n, (size_t)n);
            at += n;
        } else if (point >= n) {
            memcpy(at, d + 20 - n, (size_t)n);
            at += n;
            for (i = n; i < point; i++) *at++ = '0';
            memcpy(at, ".0", 2);
            at += 2;
        } else {
            memcpy(at, d + 20 - n, (size_t)point);
            at += point;
            *at++ = '.';
            memcpy(at, d + 20 - n + point, (size_t)(n - point));
            at += n - point;
        }
        return (size_t)(at - text);
    }
    *at++ = d[20 - n];
    if (n > 1) {
        *at++ = '.';
        memcpy(at, d + 21 - n, (size_t)(n - 1));
        at += n - 1;
    }
    point--;
    *at++ = 'e';
    *at++ = point < 0 ? '-' : '+';
    if (point < 0) point = -point;
    if (point >= 100) *at++ = (char)('0' + point / 100);
    *at++ = (char)('0' + point / 10 % 10);
    *at++ = (char)('0' + point % 10);
    return (size_t)(at - text);
}

/* csv_rows(columns): the CSV rows ("a,b,c\n" each) of equal-length 1-D float64 arrays, as
 * bytes; a cell of the same bits as the one above reuses its text (a flag, an index at rest). */
typedef struct {
    Py_buffer view;
    uint64_t bits;
    size_t len;
    char text[32];
} csv_column;

static PyObject *py_csv_rows(PyObject *self, PyObject *arg) {
    PyObject *seq, *result = NULL;
    csv_column *cols = NULL;
    Py_ssize_t ncol, n = 0, k, i, got = 0;
    char *buf = NULL, *at;
    seq = PySequence_Fast(arg, "csv_rows() takes a sequence of float64 arrays");
    if (seq == NULL) return NULL;
    ncol = PySequence_Fast_GET_SIZE(seq);
    cols = PyMem_Calloc(ncol > 0 ? (size_t)ncol : 1, sizeof *cols);
    if (cols == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    for (k = 0; k < ncol; k++, got++) {
        if (array_view(PySequence_Fast_GET_ITEM(seq, k), &cols[k].view, PyBUF_SIMPLE, "d",
                       k ? n : -1) < 0)
            goto done;
        if (k == 0) n = cols[0].view.shape[0];
    }
    if (ncol == 0 || n == 0) {
        result = PyBytes_FromStringAndSize("", 0);
        goto done;
    }
    buf = PyMem_Malloc((size_t)n * (size_t)ncol * 25); /* 24 characters a cell at most, and , */
    if (buf == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    if (!powers_made) make_powers();
    at = buf;
    Py_BEGIN_ALLOW_THREADS;
    for (i = 0; i < n; i++) {
        for (k = 0; k < ncol; k++) {
            csv_column *c = &cols[k];
            uint64_t bits;
            memcpy(&bits, (const double *)c->view.buf + i, sizeof bits);
            if (i == 0 || bits != c->bits) {
                double x;
                memcpy(&x, &bits, sizeof x);
                c->len = double_repr(x, c->text);
                c->bits = bits;
            }
            memcpy(at, c->text, c->len);
            at += c->len;
            *at++ = k + 1 < ncol ? ',' : '\n';
        }
    }
    Py_END_ALLOW_THREADS;
    result = PyBytes_FromStringAndSize(buf, at - buf);
done:
    PyMem_Free(buf);
    while (got > 0) PyBuffer_Release(&cols[--got].view);
    PyMem_Free(cols);
    Py_DECREF(seq);
    return result;
}

static PyMethodDef methods[] = {
    {"size", (PyCFunction)(void (*)(void))py_size, METH_FASTCALL,
     "size(h, w): bytes of state for the windows"},
    {"init", (PyCFunction)(void (*)(void))py_init, METH_FASTCALL,
     "init(state, h, w, scale, saturation, rise_step, fall_step, v_min, v_max, eta_min, "
     "min_amplitude, relative): set up a fresh state in a writable buffer of size(h, w) bytes"},
    {"step", (PyCFunction)(void (*)(void))py_step, METH_FASTCALL,
     "step(state, t, y): (index_raw, index, eta), or None for a rejected sample"},
    {"run", (PyCFunction)(void (*)(void))py_run, METH_FASTCALL,
     "run(state, t, y, raw, index, eta, kind): samples done (len(t) unless one was rejected)"},
    {"recent", (PyCFunction)(void (*)(void))py_recent, METH_FASTCALL,
     "recent(state, t, y): fill with the last samples seen, oldest first; how many"},
    {"header", py_header, METH_O, "header(state): the state's counters and sums, as a dict"},
    {"windows", (PyCFunction)(void (*)(void))py_windows, METH_FASTCALL,
     "windows(wide_window, narrow_window, sample_period): (h, w), or None if invalid"},
    {"csv_rows", py_csv_rows, METH_O,
     "csv_rows(columns): CSV rows of equal-length float64 arrays, each cell as float.__repr__"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_vibtool_observer",
                                    "The observer's C step (vibtool_observer.h).", -1, methods};

PyMODINIT_FUNC PyInit__vibtool_observer(void) {
    PyObject *m = PyModule_Create(&module);
    if (m != NULL && PyModule_AddIntConstant(m, "HEADER_BYTES", (long)sizeof(vib_observer)) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
