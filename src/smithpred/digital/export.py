"""C99 export of a :class:`~smithpred.digital.DiscreteController`, with test vectors and a test.

What is written to ``out_dir``
------------------------------
* ``NAME.h``, ``NAME.c`` — the controller: a state struct of fixed-size arrays (no malloc, only
  the C standard library), ``NAME_init``, ``NAME_reset`` and ``NAME_step(state, r, y) -> u``. In
  double precision the step performs the operations of the Python reference
  :meth:`DiscreteController.step` in the same order, with the coefficients written as C99
  hexadecimal floating constants, so it is bit-identical to Python's. ``precision="float"``
  computes where float rounding would show in double-float (:mod:`.export_float`: H, the
  window and C0 entirely, the signal path of R̂ε^(−1)).
* ``NAME_ref.h``, ``NAME_ref.c`` — the same controller in ``long double`` (the test's
  recomputation; not needed on the target).
* ``NAME_plant.h`` — the exact ZOH-sampled plant with its delay (:mod:`.plant_sampling`) for
  the closed-loop test; by default the model the controller was designed for
  (K̂/s · R̂0 · e^(−T̂d s)).
* ``NAME_test.c`` — ``NAME_test vectors FILE`` replays a CSV of inputs and compares with the
  Python outputs (``loop FILE``: in closed loop with the plant); ``NAME_test closed STEPS
  [NOISE]`` runs the loop with measurement noise (amplitude 1e-3 by default) and a biased load
  against the long-double recomputation fed the same measurements (rounded to the
  controller's type); ``NAME_test bench STEPS`` times the step.
* ``NAME_vectors.csv`` — ``r,y,u`` from a closed-loop run of the Python reference
  (``n_vectors`` rows), ``coefficients.json`` — :attr:`DiscreteController.coefficients`.

Compile with ``cc -std=c99 -Wall -Wextra -Werror -O2 NAME_test.c NAME.c NAME_ref.c -lm``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidParameterError
from ..lti import delay, series, tf
from .controller import DiscreteController, _new_state, _step
from .export_float import float_source
from .plant_sampling import sample_plant
from .sampled import sampled_loop

__all__ = ["CExport", "TOLERANCES", "export_c"]

#: Relative tolerances (of max|u|) of the test program's ``vectors`` (replay) and ``loop``
#: (closed-loop) modes. Double code is bit-identical to the Python reference in replay (rounding
#: differences of the plant's matrix products only, in closed loop). Float code, measured on the
#: thesis loop 2.3.3 at Ts = 1 ms over 10^5 steps: 3.7e-7 in replay (plain float code: 2.6e-5);
#: 8.6e-6 in closed loop, where the float measurement sets the floor — once the two loops differ
#: at all, y rounds to a neighbouring float now and then and the controller's direct gain
#: (≈ 10 from y to u) passes that on (a double controller given float y and an output off by
#: 1e-12 relative errs by 8.2e-6). Against the long-double recomputation fed the same
#: measurements, 4.5e-7 of max|u| after 10^6 and after 10^7 steps: no drift.
TOLERANCES = {"double": (1e-12, 1e-12), "float": (1e-5, 1e-5)}

_TYPES = {"double": ("double", ""), "float": ("float", "f"), "long double": ("long double", "L")}


@dataclass(frozen=True)
class CExport:
    """Paths of the exported files and the (replay, loop) tolerances of the test program."""

    header: Path
    source: Path
    test_program: Path
    vectors: Path
    sources: tuple[Path, ...]
    tolerance: tuple[float, float]


def _lit(x: float, precision: str) -> str:
    if precision == "float":
        return float(np.float32(x)).hex() + "f"
    return float(x).hex() + _TYPES[precision][1]


def _array(name: str, rows: np.ndarray, precision: str, ctype: str) -> str:
    body = ",\n".join("    /* " + ", ".join(f"{v:.9g}" for v in row) + " */\n    {"
                      + ", ".join(_lit(v, precision) for v in row) + "}" for row in rows)
    return f"static const {ctype} {name}[{len(rows)}][5] = {{\n{body}\n}};\n"


def _header(c: DiscreteController, name: str, ctype: str) -> str:
    up = name.upper()
    n_h, n_c, n_r = len(c.reference_sections), len(c.c0_sections), len(c.inverse_sections)
    fields = []
    if n_h:
        fields.append(f"    {name}_real h[{n_h}][4];    /* H sections: s1, s2, compensations */")
    fields.append(f"    {name}_real c0[{n_c}][4];   /* C0 sections */")
    fields.append(f"    {name}_real inv[{n_r}][4];  /* inverse-model sections */")
    fields.append(f"    {name}_real window[{c.N + 1}];  /* v[k-1..k-N-1] (ring) */")
    if ctype == "float":
        fields.append(f"    {name}_real window_lo[{c.N + 1}];  /* their low parts */")
    fields.append(f"    {name}_real sum;            /* sum of the N newest window values */")
    fields.append(f"    {name}_real csum;           /* its compensation */")
    fields.append(f"    {name}_real fresh;          /* exact restart accumulator */")
    fields.append(f"    {name}_real cfresh;         /* its compensation */")
    fields.append("    int pos;                     /* ring index of v[k-N-1] */")
    fields.append("    int count;                   /* steps since the last restart */")
    if c.computation_delay:
        fields.append(f"    {name}_real line[{c.computation_delay}];  /* computation delay */")
        fields.append("    int lpos;")
    return f"""/* {name}.h - sampled Smith predictor generated by smithpred (Ts = {c.Ts!r} s).
 * u = step(state, r, y): reference r[k] and measured velocity y[k] in, torque u[k] out. */
#ifndef {up}_H
#define {up}_H

typedef {ctype} {name}_real;

#define {up}_TS {_lit(c.Ts, 'double')}
#define {up}_WINDOW_N {c.N}

typedef struct {{
{chr(10).join(fields)}
}} {name}_state;

void {name}_init({name}_state *s);
void {name}_reset({name}_state *s);
{name}_real {name}_step({name}_state *s, {name}_real r, {name}_real y);

#endif
"""


def _source(c: DiscreteController, name: str, precision: str) -> str:
    T = f"{name}_real"
    n_h, n_c, n_r = len(c.reference_sections), len(c.c0_sections), len(c.inverse_sections)
    arrays = _array("C0", c.c0_sections, precision, T) + _array("INV", c.inverse_sections,
                                                                   precision, T)
    if n_h:
        arrays += _array("HREF", c.reference_sections, precision, T)
    zero = "0.0f" if precision == "float" else "0.0" + _TYPES[precision][1]
    resets = []
    for arr, n in (("h", n_h), ("c0", n_c), ("inv", n_r)):
        if n:
            resets.append(f"    for (i = 0; i < {n}; ++i) for (j = 0; j < 4; ++j) "
                          f"s->{arr}[i][j] = {zero};")
    resets.append(f"    for (i = 0; i < {c.N + 1}; ++i) s->window[i] = {zero};")
    if precision == "float":
        resets.append(f"    for (i = 0; i < {c.N + 1}; ++i) s->window_lo[i] = {zero};")
    resets.append(f"    s->sum = {zero};\n    s->csum = {zero};\n    s->fresh = {zero};\n"
                  f"    s->cfresh = {zero};\n    s->pos = 0;\n    s->count = 0;")
    if c.computation_delay:
        resets.append(f"    for (i = 0; i < {c.computation_delay}; ++i) s->line[i] = {zero};"
                      "\n    s->lpos = 0;")
    rf = f"sections(s->h, HREF, {n_h}, r)" if n_h else "r"
    tail = "    return u;"
    if c.computation_delay:
        tail = (f"    {{\n        {T} out = s->line[s->lpos];\n        s->line[s->lpos] = u;\n"
                f"        s->lpos = s->lpos + 1 < {c.computation_delay} ? s->lpos + 1 : 0;\n"
                "        return out;\n    }")
    if precision == "float":
        return float_source(c, name, "\n".join(resets), tail)
    return f"""/* {name}.c - generated by smithpred; see {name}.h. C99, no dynamic memory.
 * Sections: (b0 d^2 + b1 d + b2)/(d^2 + a1 d + a2), d = (z - 1)/Ts, rows {{b0, b1, b2, a1, a2}}.
 * The window sum is restarted exactly every N steps (bounded rounding, no drift). */
#include "{name}.h"

static const {T} TS = {_lit(c.Ts, precision)};
static const {T} KINV = {_lit(1.0 / c.K_hat, precision)};
static const {T} FTAP = {_lit(c.f, precision)};
{arrays}
/* One step of a chain of sections; the state additions are compensated (Kahan). */
static {T} sections({T} st[][4], const {T} co[][5], int n, {T} x)
{{
    int i;
    for (i = 0; i < n; ++i) {{
        const {T} *c = co[i];
        {T} y = c[0] * x + st[i][0];
        {T} i1 = TS * (c[1] * x - c[3] * y + st[i][1]) - st[i][2];
        {T} t1 = st[i][0] + i1;
        {T} i2 = TS * (c[2] * x - c[4] * y) - st[i][3];
        {T} t2 = st[i][1] + i2;
        st[i][2] = (t1 - st[i][0]) - i1;
        st[i][3] = (t2 - st[i][1]) - i2;
        st[i][0] = t1;
        st[i][1] = t2;
        x = y;
    }}
    return x;
}}

void {name}_reset({name}_state *s)
{{
    int i, j;
{chr(10).join(resets)}
}}

void {name}_init({name}_state *s)
{{
    {name}_reset(s);
}}

{T} {name}_step({name}_state *s, {T} r, {T} y)
{{
    {T} rf = {rf};
    {T} e = rf - y;
    int pos = s->pos;
    int nxt = pos + 1 < {c.N + 1} ? pos + 1 : 0;
    {T} m = TS * (s->sum + FTAP * s->window[pos]);
    {T} v = sections(s->c0, C0, {n_c}, e - m);
    {T} u = sections(s->inv, INV, {n_r}, v * KINV);
    {T} old = s->window[nxt];
    s->window[pos] = v;
    s->pos = nxt;
    {{
        {T} inc = v - s->cfresh;
        {T} t = s->fresh + inc;
        s->cfresh = (t - s->fresh) - inc;
        s->fresh = t;
    }}
    s->count += 1;
    if (s->count == {c.N}) {{
        s->sum = s->fresh;
        s->csum = s->cfresh;
        s->fresh = {zero};
        s->cfresh = {zero};
        s->count = 0;
    }} else {{
        {T} inc = (v - old) - s->csum;
        {T} t = s->sum + inc;
        s->csum = (t - s->sum) - inc;
        s->sum = t;
    }}
{tail}
}}
"""


def _plant_header(plant: Any, c: DiscreteController, name: str) -> str:
    sp = sample_plant(plant, c.Ts)
    n = sp.Phi.shape[0]

    def mat(rows: np.ndarray) -> str:
        return "{" + ", ".join("{" + ", ".join(float(v).hex() for v in r) + "}"
                               for r in np.atleast_2d(rows)) + "}"

    return f"""/* {name}_plant.h - exact ZOH-sampled plant with its delay, for the closed-loop test.
 * x[k+1] = PHI x[k] + G1 u[k-NP-1] + G0 u[k-NP], y[k] = CY x[k]. */
#define PLANT_NX {n}
#define PLANT_NP {sp.Np}
static const double PHI[{n}][{n}] = {mat(sp.Phi)};
static const double G0[{n}] = {mat(sp.Gamma0.T)[1:-1]};
static const double G1[{n}] = {mat(sp.Gamma1.T)[1:-1]};
static const double CY[{n}] = {mat(sp.C)[1:-1]};
"""


def _test_program(c: DiscreteController, name: str, precision: str, tol: float) -> str:
    T = f"{name}_real"
    R = f"{name}_ref"
    # the window sum the step uses: double-float (hi - compensation, hi + lo values) in float
    window_value, sum_value = (
        ("(long double)s.window[i] + s.window_lo[i]", "((long double)s.sum - s.csum)")
        if precision == "float" else ("(long double)s.window[i]", "(long double)s.sum"))
    return f"""/* {name}_test.c - tests of the generated controller (see the smithpred docs). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>
#include "{name}.h"
#include "{R}.h"
#include "{name}_plant.h"

static unsigned long long rng = 88172645463325252ULL;
static double noise(void)
{{
    rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}}

static long double state_max(const {name}_state *s)
{{
    long double m = 0.0L;
    size_t i;
    for (i = 0; i < sizeof(s->c0) / sizeof(s->c0[0][0]); ++i)
        if (fabsl((long double)(&s->c0[0][0])[i]) > m) m = fabsl((long double)(&s->c0[0][0])[i]);
    for (i = 0; i < sizeof(s->inv) / sizeof(s->inv[0][0]); ++i)
        if (fabsl((long double)(&s->inv[0][0])[i]) > m) m = fabsl((long double)(&s->inv[0][0])[i]);
    for (i = 0; i < sizeof(s->window) / sizeof(s->window[0]); ++i)
        if (fabsl((long double)s->window[i]) > m) m = fabsl((long double)s->window[i]);
    if (fabsl((long double)s->sum) > m) m = fabsl((long double)s->sum);
    if (fabsl((long double)s->fresh) > m) m = fabsl((long double)s->fresh);
    return m;
}}

/* the sampled plant: y = start + CY x; advance stores the input u[k] and steps x with the
 * delayed inputs u[k-NP] and u[k-NP-1] */
static double plant_output(double start, const double x[PLANT_NX])
{{
    double y = start;
    int i;
    for (i = 0; i < PLANT_NX; ++i) y += CY[i] * x[i];
    return y;
}}

static void plant_advance(double x[PLANT_NX], double ubuf[PLANT_NP + 2], int *head, double u)
{{
    double xn[PLANT_NX], a, b;
    int i, j;
    ubuf[*head] = u;
    a = ubuf[(*head + 2) % (PLANT_NP + 2)];  /* u[k-NP] */
    b = ubuf[(*head + 1) % (PLANT_NP + 2)];  /* u[k-NP-1] */
    *head = (*head + 1) % (PLANT_NP + 2);
    for (i = 0; i < PLANT_NX; ++i) {{
        double acc = G0[i] * a + G1[i] * b;
        for (j = 0; j < PLANT_NX; ++j) acc += PHI[i][j] * x[j];
        xn[i] = acc;
    }}
    for (i = 0; i < PLANT_NX; ++i) x[i] = xn[i];
}}

/* closed = 0: replay (r, y) -> u; closed = 1: close the loop with the plant, adding the file's
 * measurement noise and load, and compare u with the Python closed loop. */
static int run_vectors(const char *path, int closed, double tol)
{{
    static double ubuf[PLANT_NP + 2];
    FILE *f = fopen(path, "r");
    char line[512];
    double r, nz, load, yref, uref, err = 0.0, umax = 0.0, x[PLANT_NX];
    long n = 0;
    int i, head = 0;
    {name}_state s;
    if (!f) {{ fprintf(stderr, "cannot open %s\\n", path); return 2; }}
    {name}_init(&s);
    for (i = 0; i < PLANT_NX; ++i) x[i] = 0.0;
    for (i = 0; i < PLANT_NP + 2; ++i) ubuf[i] = 0.0;
    if (!fgets(line, sizeof line, f)) {{ fclose(f); return 2; }}
    while (fgets(line, sizeof line, f)) {{
        double u, y = yref;
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf", &r, &nz, &load, &yref, &uref) != 5) break;
        y = yref;
        if (closed) y = plant_output(nz, x);
        u = (double){name}_step(&s, ({T})r, ({T})y);
        if (fabs(u - uref) > err) err = fabs(u - uref);
        if (fabs(uref) > umax) umax = fabs(uref);
        ++n;
        if (closed) plant_advance(x, ubuf, &head, u + load);
    }}
    fclose(f);
    printf("steps=%ld max_abs_error=%.17g max_abs_u=%.17g relative=%.17g tolerance=%g\\n",
           n, err, umax, umax > 0 ? err / umax : err, tol);
    return (n > 0 && err <= tol * umax) ? 0 : 1;
}}

static int run_closed(long steps, double amp)
{{
    static double ubuf[PLANT_NP + 2];
    double x[PLANT_NX];
    const double rset = 1.0, bias = 0.3;
    long double err_first = 0.0L, err_last = 0.0L, umax = 0.0L, smax = 0.0L, exact = 0.0L;
    double ymean = 0.0;
    long k, nlast = 0, tenth = steps / 10;
    int i, head = 0;
    {name}_state s;
    {R}_state sr;
    {name}_init(&s);
    {R}_init(&sr);
    for (i = 0; i < PLANT_NX; ++i) x[i] = 0.0;
    for (i = 0; i < PLANT_NP + 2; ++i) ubuf[i] = 0.0;
    for (k = 0; k < steps; ++k) {{
        double y = plant_output(0.0, x), ym;
        long double u, uref, e;
        ym = y + amp * noise();
        u = (long double){name}_step(&s, ({T})rset, ({T})ym);
        uref = {R}_step(&sr, (long double)rset, (long double)({T})ym);  /* the same input */
        e = fabsl(u - uref);
        if (k < tenth && e > err_first) err_first = e;
        if (k >= steps - tenth) {{ if (e > err_last) err_last = e; ymean += y; ++nlast; }}
        if (fabsl(uref) > umax) umax = fabsl(uref);
        if ((k & 1023) == 0 && state_max(&s) > smax) smax = state_max(&s);
        plant_advance(x, ubuf, &head, (double)u + bias);  /* load bias at the plant input */
    }}
    for (i = 0; i < {c.N + 1}; ++i)
        if (i != s.pos) exact += {window_value};
    printf("steps=%ld max_abs_u=%.10Lg err_first=%.6Lg err_last=%.6Lg state_max=%.10Lg "
           "window_sum_error=%.6Lg y_mean_last=%.12g\\n", steps, umax, err_first, err_last, smax,
           fabsl({sum_value} - exact), nlast ? ymean / nlast : 0.0);
    return isfinite((double)umax) && isfinite((double)smax) ? 0 : 1;
}}

static int run_bench(long steps)
{{
    {name}_state s;
    volatile {T} sink = 0;
    clock_t t0;
    double secs;
    long k;
    {name}_init(&s);
    t0 = clock();
    for (k = 0; k < steps; ++k) {{
        {T} y = ({T})(1e-3 * (double)(k % 97));
        sink = {name}_step(&s, ({T})1.0, y + ({T})1e-9 * sink);
    }}
    secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
    printf("ns_per_step=%.3f state_bytes=%lu\\n", 1e9 * secs / (double)steps,
           (unsigned long)sizeof s);
    return 0;
}}

int main(int argc, char **argv)
{{
    if (argc == 3 && strcmp(argv[1], "vectors") == 0) return run_vectors(argv[2], 0, {tol[0]!r});
    if (argc == 3 && strcmp(argv[1], "loop") == 0) return run_vectors(argv[2], 1, {tol[1]!r});
    if (argc == 3 && strcmp(argv[1], "closed") == 0) return run_closed(atol(argv[2]), 1e-3);
    if (argc == 4 && strcmp(argv[1], "closed") == 0)
        return run_closed(atol(argv[2]), atof(argv[3]));
    if (argc == 3 && strcmp(argv[1], "bench") == 0) return run_bench(atol(argv[2]));
    fprintf(stderr, "usage: %s vectors FILE | loop FILE | closed STEPS [NOISE] | bench STEPS\\n",
            argv[0]);
    return 2;
}}
"""


def _vectors(c: DiscreteController, plant: Any, n: int, single: bool) -> np.ndarray:
    """(r, noise, load, y, u) of a closed-loop run of the Python reference with the exact sampled
    plant: a unit step in r, a load step at the plant input, measurement noise. With ``single``
    the measurement is rounded to float before the step (as a float target receives it), so the
    vectors test the arithmetic of the float code, not the rounding of its inputs."""
    sp = sample_plant(plant, c.Ts)
    state = _new_state(c)
    rng = np.random.default_rng(0)
    x = np.zeros(sp.Phi.shape[0])
    u = np.zeros(n)
    out = np.zeros((n, 5))
    G0, G1, C = sp.Gamma0[:, 0], sp.Gamma1[:, 0], sp.C[0]
    applied = np.zeros(n)
    for k in range(n):
        nz = 1e-3 * float(rng.standard_normal())
        y = float(C @ x) + nz
        if single:
            y = float(np.float32(y))
        r = 1.0 if k > 10 else 0.0
        load = 0.3 if k > n // 2 else 0.0
        u[k] = _step(state, r, y)
        out[k] = (r, nz, load, y, u[k])
        applied[k] = u[k] + load
        a = applied[k - sp.Np] if k >= sp.Np else 0.0
        b = applied[k - sp.Np - 1] if k >= sp.Np + 1 else 0.0
        x = sp.Phi @ x + G0 * a + G1 * b
    return out


def _nominal_plant(c: DiscreteController) -> Any:
    """K̂/s · R̂0 · e^(−T̂d s): the model the controller was designed for."""
    src = c.source
    if src.modes_hat is not None:
        return src.modes_hat.with_parameters(K=src.K_hat, Td=src.Td_hat)
    return series(tf([src.K_hat], [1.0, 0.0]), delay(src.Td_hat))


def export_c(controller: DiscreteController, out_dir: Any, *, name: str = "smithpred_controller",
             precision: str = "double", plant: Any = None, n_vectors: int = 100_000) -> CExport:
    """Write the C controller, its long-double twin, test vectors and the test program.

    Parameters
    ----------
    controller : DiscreteController
    out_dir : path-like
        Created if missing.
    name : str
        C identifier prefix and file stem.
    precision : {"double", "float"}
    plant : FlexibleArm or system-like, optional
        Plant of the closed-loop vectors and test (default: the controller's own model).
    n_vectors : int
        Rows of the test vectors.

    Returns
    -------
    CExport

    Raises
    ------
    InvalidParameterError
        For a bad precision, name or n_vectors, or when the sampled loop with ``plant`` is
        unstable (naming Ts); nothing is written then.
    """
    if precision not in ("double", "float"):
        raise InvalidParameterError("precision", precision, "'double' or 'float'")
    if not (isinstance(name, str) and name.isidentifier() and name.isascii()):
        raise InvalidParameterError("name", name, "a C identifier (letters, digits, _)")
    if isinstance(n_vectors, bool) or not isinstance(n_vectors, int) or n_vectors < 1:
        raise InvalidParameterError("n_vectors", n_vectors, "an integer >= 1")
    plant = _nominal_plant(controller) if plant is None else plant
    loop = sampled_loop(plant, controller)  # validates the plant before anything is written
    if not loop.is_stable:
        raise InvalidParameterError(
            "Ts", controller.Ts, f"must give a stable sampled loop with the test plant: it is "
            f"unstable (spectral radius {loop.spectral_radius:.6g} >= 1); use a smaller Ts")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tol = TOLERANCES[precision]
    files = {
        f"{name}.h": _header(controller, name, _TYPES[precision][0]),
        f"{name}.c": _source(controller, name, precision),
        f"{name}_ref.h": _header(controller, f"{name}_ref", "long double"),
        f"{name}_ref.c": _source(controller, f"{name}_ref", "long double"),
        f"{name}_plant.h": _plant_header(plant, controller, name),
        f"{name}_test.c": _test_program(controller, name, precision, tol),
    }
    for fname, text in files.items():
        (out / fname).write_text(text)
    vec = _vectors(controller, plant, n_vectors, precision == "float")
    lines = ["r,noise,load,y,u"] + [",".join(repr(v) for v in row) for row in vec.tolist()]
    (out / f"{name}_vectors.csv").write_text("\n".join(lines) + "\n")
    (out / "coefficients.json").write_text(json.dumps(controller.coefficients, indent=2))
    return CExport(header=out / f"{name}.h", source=out / f"{name}.c",
                   test_program=out / f"{name}_test.c", vectors=out / f"{name}_vectors.csv",
                   sources=(out / f"{name}_test.c", out / f"{name}.c", out / f"{name}_ref.c"),
                   tolerance=tol)
