/* The WaypointController's common tick in C: the same IEEE operations as the Python code.
 *
 * systems/waypoint_controller.py (WaypointController._update) and the pure functions it
 * calls (systems/guidance.py, the straight-line allocation of systems/allocation.py) are
 * the reference. This module repeats their arithmetic for the common case only: a started
 * estimate, tracking not lost for longer than max_dead_reckoning, a route of two or more
 * waypoints without targets, not dwelling, goal not yet reached. Each operation is the
 * Python one, on the same operands, in the same order (no contraction into fused
 * multiply-adds: built with -ffp-contract=off), with these equivalences:
 *
 * - Python's float % is fmod with the sign fixed to the divisor's (CPython's float_rem);
 * - math.atan2 is libm's atan2 for finite arguments, with CPython's rule for y == 0;
 * - math.sin, math.cos, math.sqrt and x ** 2 are libm's sin, cos, sqrt and pow, which
 *   the interpreter calls too (pow with a volatile exponent: not folded into x * x);
 * - math.hypot is CPython's own algorithm (not libm's hypot): it is called through the
 *   interpreter.
 *
 * Anything else returns None before the state is touched, and the caller runs the Python
 * code: any input that is not finite, an operation that raises a floating-point
 * exception (invalid, division by zero, overflow; where Python would raise or produce an
 * infinity), a restart of the estimate, a hold, a mission target, dwelling.
 * tests/systems/test_controller_core.py checks both give the same bits.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <fenv.h>
#include <math.h>
#include <string.h>

static const double PI = 3.14159265358979323846;  /* math.pi */
/* The exponent of x ** 2: Python's float power calls libm's pow(x, 2.0), which is not
 * always the correctly rounded x * x (glibc's pow is within 0.52 ulp), and compilers fold
 * pow(x, 2.0) into x * x; read from a volatile, it stays a call of pow. */
static volatile double TWO = 2.0;
static PyObject *py_hypot = NULL;                /* math.hypot */

/* make_params' values, in this order: 23 scalars, B^+ (4 rows of 3), the null direction (4). */
#define N_VALUES 39
enum {
    P_PERIOD, P_LOOKAHEAD, P_ACCEPTANCE, P_ANTICIPATION, P_CRUISE, P_BRAKING,
    P_MIN_CORNER, P_HEADING_KP, P_HEADING_KD, P_VELOCITY_KP, P_DEADBAND, P_GOAL_TOL,
    P_STOP_SPEED, P_ALPHA, P_BETA, P_MAX_DR, P_DRAG_LINEAR, P_DRAG_QUADRATIC, P_MAX_THRUST,
    P_FORCE_CAP, P_MOMENT_CAP, P_YAW_UP, P_YAW_DOWN,
    P_PINV, /* 12 values: (a_i, b_i, c_i) of row i of B^+ */
    P_NULL = P_PINV + 12, /* 4 values */
};

typedef struct {
    double period, lookahead, acceptance, anticipation, cruise, braking, min_corner,
        heading_kp, heading_kd, velocity_kp, deadband, goal_tol, stop_speed, alpha, beta,
        max_dr, drag_linear, drag_quadratic, max_thrust, force_cap, moment_cap, yaw_up,
        yaw_down;
    double pa[4], pb[4], pc[4], nu[4];
    /* Constants of _straight_line_allocation, computed as it does. */
    double z[4], c[4], m[4], lo[4], hi[4];
} Params;

typedef struct {
    Py_ssize_t n;
    double *x, *y;                 /* waypoints */
    double *gc, *gs, *glen;        /* segment k-1 -> k at k (k >= 1): cos, sin, length */
    double *galpha;                /* and direction */
    double *cosv;                  /* corner cosine at k */
    char *cos_none;                /* 1 where corner_cosines has None */
} Route;

static void route_free(PyObject *capsule) {
    Route *r = (Route *)PyCapsule_GetPointer(capsule, "amphisphere.route");
    if (r == NULL) return;
    PyMem_Free(r->x);
    PyMem_Free(r->cos_none);
    PyMem_Free(r);
}

static void params_free(PyObject *capsule) {
    PyMem_Free(PyCapsule_GetPointer(capsule, "amphisphere.params"));
}

/* make_params(values): N_VALUES floats in the order of the enum. */
static PyObject *make_params(PyObject *self, PyObject *arg) {
    PyObject *seq = PySequence_Fast(arg, "make_params: expected a sequence of floats");
    if (seq == NULL) return NULL;
    if (PySequence_Fast_GET_SIZE(seq) != N_VALUES) {
        Py_DECREF(seq);
        PyErr_SetString(PyExc_ValueError, "make_params: wrong number of values");
        return NULL;
    }
    double v[N_VALUES];
    for (Py_ssize_t i = 0; i < N_VALUES; i++) {
        v[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, i));
        if (v[i] == -1.0 && PyErr_Occurred()) {
            Py_DECREF(seq);
            return NULL;
        }
    }
    Py_DECREF(seq);
    Params *p = PyMem_Calloc(1, sizeof(Params));
    if (p == NULL) return PyErr_NoMemory();
    p->period = v[P_PERIOD];
    p->lookahead = v[P_LOOKAHEAD];
    p->acceptance = v[P_ACCEPTANCE];
    p->anticipation = v[P_ANTICIPATION];
    p->cruise = v[P_CRUISE];
    p->braking = v[P_BRAKING];
    p->min_corner = v[P_MIN_CORNER];
    p->heading_kp = v[P_HEADING_KP];
    p->heading_kd = v[P_HEADING_KD];
    p->velocity_kp = v[P_VELOCITY_KP];
    p->deadband = v[P_DEADBAND];
    p->goal_tol = v[P_GOAL_TOL];
    p->stop_speed = v[P_STOP_SPEED];
    p->alpha = v[P_ALPHA];
    p->beta = v[P_BETA];
    p->max_dr = v[P_MAX_DR];
    p->drag_linear = v[P_DRAG_LINEAR];
    p->drag_quadratic = v[P_DRAG_QUADRATIC];
    p->max_thrust = v[P_MAX_THRUST];
    p->force_cap = v[P_FORCE_CAP];
    p->moment_cap = v[P_MOMENT_CAP];
    p->yaw_up = v[P_YAW_UP];
    p->yaw_down = v[P_YAW_DOWN];
    for (int i = 0; i < 4; i++) {
        p->pa[i] = v[P_PINV + 3 * i];
        p->pb[i] = v[P_PINV + 3 * i + 1];
        p->pc[i] = v[P_PINV + 3 * i + 2];
        p->nu[i] = v[P_NULL + i];
        /* As _straight_line_allocation: the products with 0 and their sums are kept. */
        p->z[i] = p->pa[i] * 0.0 + p->pb[i] * 0.0;
        p->c[i] = p->pc[i] * 0.0;
        p->m[i] = -p->nu[i];
        p->lo[i] = p->nu[i] < 0 ? 1.0 : -0.0;
        p->hi[i] = p->nu[i] < 0 ? -0.0 : 1.0;
    }
    PyObject *capsule = PyCapsule_New(p, "amphisphere.params", params_free);
    if (capsule == NULL) PyMem_Free(p);
    return capsule;
}

static int as_double(PyObject *o, double *out) {
    *out = PyFloat_AsDouble(o);
    return !(*out == -1.0 && PyErr_Occurred());
}

/* The floats of a tuple of ``size`` into ``out``; 0 with an exception set otherwise. */
static int read_tuple(PyObject *t, Py_ssize_t size, double *const out[], const char *what) {
    if (!PyTuple_Check(t) || PyTuple_GET_SIZE(t) != size) {
        PyErr_Format(PyExc_ValueError, "make_route: %s: expected tuples of %zd floats", what,
                     size);
        return 0;
    }
    for (Py_ssize_t i = 0; i < size; i++)
        if (!as_double(PyTuple_GET_ITEM(t, i), out[i])) return 0;
    return 1;
}

/* make_route(path, geometries, cosines): the route cache's lists (float pairs, None or
 * (cos, sin, length, alpha), None or cosine). */
static PyObject *make_route(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "make_route(path, geometries, cosines)");
        return NULL;
    }
    PyObject *path = PySequence_Fast(args[0], "make_route: path"), *geo = NULL, *cos = NULL;
    if (path == NULL) return NULL;
    geo = PySequence_Fast(args[1], "make_route: geometries");
    if (geo == NULL) goto fail;
    cos = PySequence_Fast(args[2], "make_route: cosines");
    if (cos == NULL) goto fail;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(path);
    if (PySequence_Fast_GET_SIZE(geo) != n || PySequence_Fast_GET_SIZE(cos) != n) {
        PyErr_SetString(PyExc_ValueError, "make_route: lists of different lengths");
        goto fail;
    }
    Route *r = PyMem_Calloc(1, sizeof(Route));
    if (r == NULL) {
        PyErr_NoMemory();
        goto fail;
    }
    PyObject *capsule = PyCapsule_New(r, "amphisphere.route", route_free);  /* frees r */
    if (capsule == NULL) {
        PyMem_Free(r);
        goto fail;
    }
    Py_ssize_t m = n > 0 ? n : 1;
    r->n = n;
    r->x = PyMem_Calloc(7 * m, sizeof(double));
    r->cos_none = PyMem_Calloc(m, 1);
    if (r->x == NULL || r->cos_none == NULL) {
        PyErr_NoMemory();
        goto fail_capsule;
    }
    r->y = r->x + m;
    r->gc = r->x + 2 * m;
    r->gs = r->x + 3 * m;
    r->glen = r->x + 4 * m;
    r->galpha = r->x + 5 * m;
    r->cosv = r->x + 6 * m;
    for (Py_ssize_t k = 0; k < n; k++) {
        double *point[2] = {&r->x[k], &r->y[k]};
        double *geometry[4] = {&r->gc[k], &r->gs[k], &r->glen[k], &r->galpha[k]};
        if (!read_tuple(PySequence_Fast_GET_ITEM(path, k), 2, point, "path")
                || (k > 0 && !read_tuple(PySequence_Fast_GET_ITEM(geo, k), 4, geometry,
                                         "geometries")))
            goto fail_capsule;
        PyObject *c = PySequence_Fast_GET_ITEM(cos, k);
        if (c == Py_None) {
            r->cos_none[k] = 1;
        } else if (!as_double(c, &r->cosv[k])) {
            goto fail_capsule;
        }
    }
    Py_DECREF(path);
    Py_DECREF(geo);
    Py_DECREF(cos);
    return capsule;
fail_capsule:
    Py_DECREF(capsule);
fail:
    Py_XDECREF(path);
    Py_XDECREF(geo);
    Py_XDECREF(cos);
    return NULL;
}

/* CPython's float_rem (x % y for floats, y != 0). */
static inline double py_mod(double v, double w) {
    double mod = fmod(v, w);
    if (mod) {
        if ((w < 0) != (mod < 0)) mod += w;
    } else {
        mod = copysign(0.0, w);
    }
    return mod;
}

/* guidance.segment_frame on segment k-1 -> k: along-track s and cross-track e of (x, y). */
static inline void segment_frame(const Route *rt, long k, double x, double y, double *s,
                                 double *e) {
    const double rx = x - rt->x[k - 1], ry = y - rt->y[k - 1];
    *s = rt->gc[k] * rx + rt->gs[k] * ry;
    *e = -rt->gs[k] * rx + rt->gc[k] * ry;
}

/* guidance.wrap_angle: (a + pi) % (2 pi) - pi. */
static inline double wrap_angle(double a) { return py_mod(a + PI, 2.0 * PI) - PI; }

/* math.atan2 for finite arguments (CPython's m_atan2: its rule for y == 0, then libm). */
static inline double py_atan2(double y, double x) {
    if (y == 0.0) return copysign(1.0, x) == 1.0 ? copysign(0.0, y) : copysign(PI, y);
    return atan2(y, x);
}

/* math.hypot through the interpreter; 0 on error (a Python exception is set). */
static int hypot2(double a, double b, double *out) {
    PyObject *args[2];
    args[0] = PyFloat_FromDouble(a);
    args[1] = PyFloat_FromDouble(b);
    PyObject *result = NULL;
    if (args[0] != NULL && args[1] != NULL)
        result = PyObject_Vectorcall(py_hypot, args, 2, NULL);
    Py_XDECREF(args[0]);
    Py_XDECREF(args[1]);
    if (result == NULL) return 0;
    *out = PyFloat_AsDouble(result);
    Py_DECREF(result);
    return !(*out == -1.0 && PyErr_Occurred());
}

#define HYPOT(a, b, out) do { if (!hypot2((a), (b), &(out))) goto error; } while (0)
#define FP_TROUBLE (FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW)

/* allocation._straight_line_allocation's allocate(wrench, max_thrust), for a finite wrench. */
static int allocate(const Params *p, double x, double y, double n, double out[4]) {
    const double max_thrust = p->max_thrust;
    double limit = p->force_cap * max_thrust;
    if (x > limit || -limit > x || y > limit || -limit > y) {
        double big = fabs(x), other = fabs(y), h;
        big = other > big ? other : big;
        x = x / big;
        y = y / big;
        if (!hypot2(x, y, &h)) return 0;
        x = p->force_cap * x / h;
        y = p->force_cap * y / h;
    } else {
        x = x / max_thrust;
        y = y / max_thrust;
    }
    limit = p->moment_cap * max_thrust;
    n = (n > limit || -limit > n) ? copysign(p->moment_cap, n) : n / max_thrust;
    double s;
    if (n > 0)
        s = n <= p->yaw_up ? 1.0 : p->yaw_up / n;
    else if (n < 0)
        s = n >= p->yaw_down ? 1.0 : p->yaw_down / n;
    else
        s = 1.0;
    double a[4], b[4], l[4], h[4], q[4];
    for (int i = 0; i < 4; i++) {
        a[i] = s * (p->z[i] + p->pc[i] * n);
        b[i] = p->pa[i] * x + p->pb[i] * y + p->c[i];
    }
    for (int i = 0; i < 4; i++) {
        l[i] = (p->lo[i] - a[i]) / p->nu[i];
        h[i] = (p->hi[i] - a[i]) / p->nu[i];
        q[i] = b[i] / p->m[i];
    }
    double mu_low = l[0] + q[0], mu_high = h[0] + q[0], v;
    for (int i = 1; i < 4; i++) {
        v = l[i] + q[i];
        if (v > mu_low) mu_low = v;
        v = h[i] + q[i];
        if (v < mu_high) mu_high = v;
    }
    if (mu_low + 1e-12 < mu_high) {
        double mu = 0.0;
        if (mu_low > 0.0) mu = mu_low;
        if (mu_high < mu) mu = mu_high;
        for (int i = 0; i < 4; i++) {
            v = a[i] + b[i] + mu * p->nu[i];
            if (0.0 > v) v = 0.0;
            if (1.0 < v) v = 1.0;
            out[i] = v * max_thrust;
        }
        return 1;
    }
    /* The LP step: the pairs in the Python code's order (lower bound i outer, upper j inner). */
    double lam = 1.0;
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++) {
            if (i == j) continue;
            if (j > i) {
                double d = q[i] - q[j];
                if (d > 1e-15) {
                    v = (h[j] - l[i]) / d;
                    if (v < lam) lam = v;
                }
            } else {
                double d = q[j] - q[i];  /* the Python code's d_ji */
                if (d < -1e-15) {
                    v = (h[j] - l[i]) / (q[i] - q[j]);
                    if (v < lam) lam = v;
                }
            }
        }
    }
    if (0.0 > lam) lam = 0.0;
    mu_low = l[0] + q[0] * lam;
    mu_high = h[0] + q[0] * lam;
    for (int i = 1; i < 4; i++) {
        v = l[i] + q[i] * lam;
        if (v > mu_low) mu_low = v;
    }
    for (int i = 1; i < 4; i++) {
        v = h[i] + q[i] * lam;
        if (v < mu_high) mu_high = v;
    }
    double mu;
    if (mu_low <= mu_high) {
        mu = 0.0;
        if (mu_low > 0.0) mu = mu_low;
        if (mu_high < mu) mu = mu_high;
    } else {
        mu = 0.5 * (mu_low + mu_high);
    }
    for (int i = 0; i < 4; i++) {
        v = a[i] + lam * b[i] + mu * p->nu[i];
        if (0.0 > v) v = 0.0;
        if (1.0 < v) v = 1.0;
        out[i] = v * max_thrust;
    }
    return 1;
}

static int get_doubles(PyObject *o, Py_buffer *view, Py_ssize_t n, int writable) {
    if (PyObject_GetBuffer(o, view, (writable ? PyBUF_WRITABLE : 0) | PyBUF_FORMAT
                           | PyBUF_C_CONTIGUOUS) < 0)
        return 0;
    if (view->itemsize != sizeof(double) || view->len != n * (Py_ssize_t)sizeof(double)
            || view->format == NULL || strcmp(view->format, "d") != 0) {
        PyBuffer_Release(view);
        PyErr_SetString(PyExc_ValueError, "controller core: expected float64 arrays");
        return 0;
    }
    return 1;
}

/* step(params, route, memory, measured, valid, thrusts) -> None or flags.
 *
 * memory: the controller's memory group (12 float64) and thrusts its jet thrusts group (4
 * float64), both written in place when handled; measured: the measured pose (3 float64);
 * valid: the measurement_valid input (1 float64). None: not handled (nothing written), run
 * the Python code. Flags: 1 when the status (index, reached) changed, plus 2 when the goal
 * is reached.
 */
static PyObject *step(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError, "step(params, route, memory, measured, valid, thrusts)");
        return NULL;
    }
    const Params *p = PyCapsule_GetPointer(args[0], "amphisphere.params");
    if (p == NULL) return NULL;
    const Route *rt = PyCapsule_GetPointer(args[1], "amphisphere.route");
    if (rt == NULL) return NULL;
    Py_buffer mb, sb, vb, tb;
    if (!get_doubles(args[2], &mb, 12, 1)) return NULL;
    if (!get_doubles(args[3], &sb, 3, 0)) {
        PyBuffer_Release(&mb);
        return NULL;
    }
    if (!get_doubles(args[4], &vb, 1, 0)) {
        PyBuffer_Release(&mb);
        PyBuffer_Release(&sb);
        return NULL;
    }
    if (!get_doubles(args[5], &tb, 4, 1)) {
        PyBuffer_Release(&mb);
        PyBuffer_Release(&sb);
        PyBuffer_Release(&vb);
        return NULL;
    }
    double *memory = (double *)mb.buf;
    double mx = ((double *)sb.buf)[0], my = ((double *)sb.buf)[1], mpsi = ((double *)sb.buf)[2];
    double valid_value = ((double *)vb.buf)[0];
    PyBuffer_Release(&sb);
    PyBuffer_Release(&vb);

    double x = memory[0], y = memory[1], psi = memory[2], vx = memory[3], vy = memory[4],
           r = memory[5], started = memory[6], lost = memory[7], index0 = memory[8],
           reached0 = memory[9], count0 = memory[10], dwell0 = memory[11];
    PyObject *result;
    for (int i = 0; i < 12; i++)
        if (!isfinite(memory[i])) goto not_handled;
    if (!(isfinite(mx) && isfinite(my) && isfinite(mpsi) && isfinite(valid_value)))
        goto not_handled;
    const int valid = valid_value > 0.5;
    const Py_ssize_t n = rt->n;
    /* The common case only (else the Python code). */
    if (!(started > 0.5) || !(reached0 < 0.5) || !(dwell0 < 0) || n < 2 || count0 != 0.0
            || !(index0 > -1e15 && index0 < 1e15))
        goto not_handled;
    feclearexcept(FE_ALL_EXCEPT);

    const double period = p->period;
    const int holding = lost > p->max_dr;
    const double since = lost + period;
    lost = valid ? 0.0 : lost + period;
    if (holding && valid) goto not_handled;  /* restart from the measurement */
    {   /* guidance.alpha_beta_step */
        const double dt = period;
        const double px = x + dt * vx, py = y + dt * vy, ppsi = psi + dt * r;
        if (!valid) {
            x = px;
            y = py;
            psi = wrap_angle(ppsi);
        } else {
            const double ex = mx - px, ey = my - py, epsi = wrap_angle(mpsi - ppsi);
            const double gap = since;
            const double fraction = p->beta * gap / dt;
            const double gain = (1.0 < fraction ? 1.0 : fraction) / gap;
            x = px + p->alpha * ex;
            y = py + p->alpha * ey;
            psi = wrap_angle(ppsi + p->alpha * epsi);
            vx = vx + gain * ex;
            vy = vy + gain * ey;
            r = r + gain * epsi;
        }
    }
    if (lost > p->max_dr) goto not_handled;  /* hold */

    double thrusts[4] = {0.0, 0.0, 0.0, 0.0};
    double speed, radius;
    HYPOT(vx, vy, speed);
    radius = speed * p->anticipation;
    radius = radius > p->acceptance ? radius : p->acceptance;
    long index = (long)index0;  /* int(index0) */
    double reached = reached0;
    {   /* guidance.advance_waypoint, no limit */
        const long last = (long)n - 1;
        index = index < last ? index : last;
        index = index > 1 ? index : 1;
        while (index < last) {
            double s, e, gap;
            segment_frame(rt, index, x, y, &s, &e);
            HYPOT(rt->x[index] - x, rt->y[index] - y, gap);
            if (gap <= radius || s >= rt->glen[index])
                index += 1;
            else
                break;
        }
    }
    int have_course = 0;
    double course = 0.0, u_d = 0.0;
    {
        const long last = (long)n - 1;
        double distance;
        HYPOT(rt->x[last] - x, rt->y[last] - y, distance);
        if (valid && distance <= p->goal_tol && speed <= p->stop_speed) {
            reached = 1.0;
        } else if (distance <= p->goal_tol) {
            have_course = 1;  /* brake to rest */
            course = 0.0;
            u_d = 0.0;
        } else {
            const double stop_distance = distance;
            const double ax = rt->x[index], ay = rt->y[index];
            double aim_distance;
            HYPOT(ax - x, ay - y, aim_distance);
            int passed = 0;
            if (index == last) {
                double s, e;
                segment_frame(rt, index, x, y, &s, &e);
                passed = s >= rt->glen[index];
            }
            if (index == last && (aim_distance <= p->lookahead || passed)) {
                course = py_atan2(ay - y, ax - x);  /* home on it */
            } else {  /* guidance.los_course */
                double s, e;
                segment_frame(rt, index, x, y, &s, &e);
                course = wrap_angle(rt->galpha[index] + py_atan2(-e, p->lookahead));
            }
            double corner;  /* guidance.corner_speed */
            if (index >= (long)n - 1) {
                corner = 0.0;
            } else if (rt->cos_none[index]) {
                corner = p->cruise;
            } else {
                const double cos_turn = rt->cosv[index];
                corner = p->cruise * (cos_turn > p->min_corner ? cos_turn : p->min_corner);
            }
            {   /* guidance.desired_speed */
                const double cruise = p->cruise, deceleration = p->braking;
                const double braking = sqrt(2.0 * deceleration
                                            * (0.0 > stop_distance ? 0.0 : stop_distance));
                const double passing = cruise < corner ? cruise : corner;
                const double cornering = sqrt(pow(passing, TWO) + 2.0 * deceleration
                                              * (0.0 > aim_distance ? 0.0 : aim_distance));
                const double fastest = braking < cruise ? braking : cruise;
                u_d = cornering < fastest ? cornering : fastest;
            }
            have_course = 1;
        }
    }
    if (fetestexcept(FP_TROUBLE)) goto not_handled;
    if (have_course) {
        const double dvx = u_d * cos(course), dvy = u_d * sin(course);
        double f0, f1, psi_d;
        {   /* guidance.translation_force */
            double dspeed;
            HYPOT(dvx, dvy, dspeed);
            const double k = dspeed > 0
                ? (p->drag_linear + p->drag_quadratic * fabs(dspeed)) * dspeed / dspeed : 0.0;
            f0 = k * dvx + p->velocity_kp * (dvx - vx);
            f1 = k * dvy + p->velocity_kp * (dvy - vy);
        }
        {   /* guidance.heading_for_force */
            double size;
            HYPOT(f0, f1, size);
            if (size < p->deadband) {
                psi_d = psi;
            } else {
                const double forward = py_atan2(f1, f0);
                const double backward = wrap_angle(forward + PI);
                psi_d = fabs(wrap_angle(forward - psi)) <= fabs(wrap_angle(backward - psi))
                    ? forward : backward;
            }
        }
        const double c = cos(psi), s_ = sin(psi);
        const double w0 = c * f0 + s_ * f1;
        const double w1 = -s_ * f0 + c * f1;
        const double w2 = p->heading_kp * wrap_angle(psi_d - psi) - p->heading_kd * r;
        if (!(isfinite(w0) && isfinite(w1) && isfinite(w2)) || !(0.0 < p->max_thrust
                                                                  && p->max_thrust < INFINITY))
            goto not_handled;  /* the Python allocation raises */
        if (!allocate(p, w0, w1, w2, thrusts)) goto error;
    }
    if (fetestexcept(FP_TROUBLE)) goto not_handled;

    memory[0] = x;
    memory[1] = y;
    memory[2] = psi;
    memory[3] = vx;
    memory[4] = vy;
    memory[5] = r;
    memory[6] = started;
    memory[7] = lost;
    memory[8] = (double)index;
    memory[9] = reached;
    memory[10] = 0.0;  /* float(int(count)), count 0 */
    memory[11] = dwell0;
    memcpy(tb.buf, thrusts, sizeof(thrusts));
    result = PyLong_FromLong(((double)index != index0 || reached != reached0)
                             + 2 * (reached > 0.5));
    PyBuffer_Release(&mb);
    PyBuffer_Release(&tb);
    return result;
not_handled:
    PyBuffer_Release(&mb);
    PyBuffer_Release(&tb);
    if (PyErr_Occurred()) return NULL;
    Py_RETURN_NONE;
error:
    PyBuffer_Release(&mb);
    PyBuffer_Release(&tb);
    return NULL;
}

static PyMethodDef methods[] = {
    {"make_params", (PyCFunction)make_params, METH_O,
     "make_params(values) -> the controller parameters for step()."},
    {"make_route", (PyCFunction)(void (*)(void))make_route, METH_FASTCALL,
     "make_route(path, geometries, cosines) -> the route for step()."},
    {"step", (PyCFunction)(void (*)(void))step, METH_FASTCALL,
     "step(params, route, memory, measured, valid, thrusts) -> None or flags."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_controller_core",
    "The WaypointController's common tick in C (systems/_controller_core.c).", -1, methods,
};

PyMODINIT_FUNC PyInit__controller_core(void) {
    PyObject *math = PyImport_ImportModule("math");
    if (math == NULL) return NULL;
    py_hypot = PyObject_GetAttrString(math, "hypot");
    Py_DECREF(math);
    if (py_hypot == NULL) return NULL;
    return PyModule_Create(&module);
}
