/* _vibtool_observer: the C observer step (vibtool_observer.c) over Python buffers.
 *
 * Glue only: the state is any writable buffer (vibtool uses a bytearray, which pickles and
 * copies as bytes) checked with vib_valid before each use, so no Python object can make the
 * step index outside its memory; arrays are C-contiguous buffers of float64 ('d') or int8
 * ('b') (numpy arrays). vibtool/observer/kernel.py is the Python side.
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


/* csv_rows(columns): the CSV rows ("a,b,c\n" each) of equal-length 1-D float64 arrays, as
 * bytes. Each cell is float.__repr__'s own text (PyOS_double_to_string, 'r', with the ".0"
 * of repr), so the bytes are the Python writer's; a cell of the same bits as the one above
 * reuses its text (a flag, an index at rest). */
typedef struct {
    Py_buffer view;
    uint64_t bits;
    int have;
    size_t len;
    char text[40];
} csv_column;

static PyObject *py_csv_rows(PyObject *self, PyObject *arg) {
    PyObject *seq, *result = NULL;
    csv_column *cols = NULL;
    Py_ssize_t ncol, n = 0, k, i, got = 0;
    char *buf = NULL, *at;
    size_t cap;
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
    /* a repr is at most 24 characters ("-2.2250738585072014e-308"), plus its separator */
    cap = (size_t)n * (size_t)ncol * 25;
    buf = PyMem_Malloc(cap);
    if (buf == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    at = buf;
    for (i = 0; i < n; i++) {
        for (k = 0; k < ncol; k++) {
            csv_column *c = &cols[k];
            double x = ((const double *)c->view.buf)[i];
            uint64_t bits;
            memcpy(&bits, &x, sizeof bits);
            if (!c->have || bits != c->bits) {
                char *text = PyOS_double_to_string(x, 'r', 0, Py_DTSF_ADD_DOT_0, NULL);
                size_t len;
                if (text == NULL) goto done;
                len = strlen(text);
                if (len >= sizeof c->text) {
                    PyMem_Free(text);
                    PyErr_SetString(PyExc_SystemError, "csv_rows: unexpected float text");
                    goto done;
                }
                memcpy(c->text, text, len);
                PyMem_Free(text);
                c->len = len;
                c->bits = bits;
                c->have = 1;
            }
            memcpy(at, c->text, c->len);
            at += c->len;
            *at++ = k + 1 < ncol ? ',' : '\n';
        }
    }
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
