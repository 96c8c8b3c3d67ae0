"""The float C step of the export: double-float (hi + lo pairs of floats) where float fails.

Diagnosis
---------
Measured on the thesis loop 2.3.3 at Ts = 1 ms, error of u against the double Python reference
relative to max|u|, replaying 10^5 closed-loop vectors. Plain float code with the double code's
operations: 2.6e-5. Coefficients (and Ts, 1/K̂) rounded to float in double arithmetic: 1.7e-7;
float arithmetic (Python model): 2.6e-5. What counts is where a value on the signal path is
*stored* in float: each section's output ``y = b0·x + s1`` (its product, its sum and the state
it reads), the error e, the window's ``m = Ts·S`` and ``v/K̂``, 1.4e-6 to 1.2e-5 each (H 1.9e-6,
C0 2.1e-5, R̂ε^(−1) 8e-6, window 1.2e-5 in all); the increments ``Ts·(…)`` added to the states
are 1e-8 to 2e-7. One float rounding of ``v/K̂`` alone costs 3.8e-6, because R̂ε^(−1) is a lead
filter whose gain rises to ≈ 1/(ε²ω0²) ≈ 110 (ε = 1e-3): a relative rounding of a value upstream
of it reaches u amplified about 60-fold relative to max|u|.

With that signal path in double-float the replay error falls to 6e-7, but a second effect
shows over long runs: against a long-double recomputation fed the same measurements, the error
grows linearly (2e-6 after 10^6 steps, 2e-5 after 10^7). The internal model of Cv (poles at
z = 1 and e^(±jω_d Ts)) integrates any bias that reaches it: float coefficients move those
poles off the unit circle (|p| − 1 = +2.9e-12 with C0 and Ts rounded), and float increments and
products bias the fixed points of H and C0 by an ulp. With H, e, C0 and the window computed
exactly the error stays at 1.6e-7 over 10^7 steps, so these are done in full double-float.

What the float code does
------------------------
* H, e = H r − y, the window ``m = Ts·(S + f·v[k−N−1])``, e − m and C0: full double-float —
  coefficients as ``hi + lo`` pairs (with the Veltkamp halves of ``hi`` for exact products),
  states, products and sums (Knuth's TwoSum, Dekker's product); the window holds v as hi and lo
  (with v rounded to float in the window, a noise-free run drifts: 3e-7 → 2.5e-6 of max|u|
  between 10^6 and 10^7 steps; with measurement noise the rounding averages out).
  Absolute error ~u_f²·|operands| (u_f = 2^−24), so the internal-model poles stay on the unit
  circle to about 1e-14 and no bias builds up.
* v/K̂ and R̂ε^(−1), downstream of the internal model: the signal path (section outputs and the
  states they read) in double-float; coefficients float, states the compensated (Kahan) pairs
  of the double code, increments ``Ts·(…)`` plain float from the hi parts — their rounding stays
  bounded (R̂ε^(−1) is stable) and is not amplified by the lead.

The measured figures are in :data:`.export.TOLERANCES`. The transformations need IEEE float
evaluated in float (``FLT_EVAL_METHOD == 0``; the source refuses to compile otherwise) and no
``-ffast-math``; contraction into FMA leaves them exact.
"""

from __future__ import annotations

import numpy as np

from .controller import DiscreteController

__all__ = ["float_source", "split"]

_SPLIT = np.float32(4097.0)  # 2^12 + 1: Veltkamp split of a 24-bit significand


def split(x: float) -> tuple[float, float, float, float]:
    """``(hi, lo, hi_h, hi_l)``: x as a double-float pair (``hi`` = x rounded to float, ``lo`` =
    the rest rounded to float) and the Veltkamp halves of ``hi`` (12 bits each, computed in
    float as the C code would).

    Examples
    --------
    >>> hi, lo, h, l = split(0.1)
    >>> abs(hi + lo - 0.1) < 1e-15 and h + l == hi
    True
    """
    hi = np.float32(x)
    lo = np.float32(x - float(hi))
    t = _SPLIT * hi
    h = t - (t - hi)
    return float(hi), float(lo), float(h), float(hi - h)


def _f(x: float) -> str:
    return float(np.float32(x)).hex() + "f"


def _quad(x: float) -> str:
    return "{" + ", ".join(_f(v) for v in split(x)) + "}"


def _exact_array(name: str, rows: np.ndarray, ctype: str) -> str:
    """Rows of five coefficients, each ``{hi, lo, hi_h, hi_l}``."""
    body = ",\n".join("    /* " + ", ".join(f"{v:.17g}" for v in row) + " */\n    {"
                      + ", ".join(_quad(v) for v in row) + "}" for row in rows)
    return f"static const {ctype} {name}[{len(rows)}][5][4] = {{\n{body}\n}};\n"


def _array(name: str, rows: np.ndarray, ctype: str) -> str:
    """Rows ``{b0, b1, b2, a1, a2, b0_h, b0_l}`` (float coefficients, halves of b0)."""
    body = ",\n".join("    /* " + ", ".join(f"{v:.9g}" for v in row) + " */\n    {"
                      + ", ".join(_f(v) for v in row) + ", "
                      + ", ".join(_f(v) for v in split(row[0])[2:]) + "}" for row in rows)
    return f"static const {ctype} {name}[{len(rows)}][7] = {{\n{body}\n}};\n"


def float_source(c: DiscreteController, name: str, resets: str, tail: str) -> str:
    """The float ``NAME.c`` (``resets``/``tail``: the reset body and the return statement, as
    in the double source)."""
    T = f"{name}_real"
    n_h, n_c, n_r = len(c.reference_sections), len(c.c0_sections), len(c.inverse_sections)
    arrays = _exact_array("C0", c.c0_sections, T) + _array("INV", c.inverse_sections, T)
    if n_h:
        arrays += _exact_array("HREF", c.reference_sections, T)
    rf = f"    exact_sections(s->h, HREF, {n_h}, &rh, &rl);\n" if n_h else ""
    return f"""/* {name}.c - generated by smithpred; see {name}.h. C99, no dynamic memory.
 * Sections: (b0 d^2 + b1 d + b2)/(d^2 + a1 d + a2), d = (z - 1)/Ts, rows {{b0, b1, b2, a1, a2}}.
 * Double-float arithmetic (a value is hi + lo, two floats): H, the window and C0 entirely (the
 * internal model of the predictor integrates any bias reaching it), the signal path of 1/K and
 * the inverse model R^-1 (a lead filter: it amplifies roundings upstream of it). The window sum
 * is restarted exactly every N steps (bounded rounding, no drift). */
#include <float.h>
#include "{name}.h"

#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#error "the double-float arithmetic needs float expressions evaluated in float"
#endif

/* constants as {{hi, lo, halves of hi}} */
static const {T} TS[4] = {_quad(c.Ts)};
static const {T} FTAP[4] = {_quad(c.f)};
static const {T} KINV[4] = {_quad(1.0 / c.K_hat)};
{arrays}
/* a + b = *s + *e exactly (TwoSum). */
static inline void two_sum({T} a, {T} b, {T} *s, {T} *e)
{{
    {T} t = a + b;
    {T} bb = t - a;
    *s = t;
    *e = (a - (t - bb)) + (b - bb);
}}

/* *h + *l renormalised (|*h| >= |*l| up to rounding). */
static inline void renorm({T} *h, {T} *l)
{{
    {T} t = *h + *l;
    *l = *l - (t - *h);
    *h = t;
}}

/* c x = *p + *e exactly (Dekker), c given with its halves ch + cl. */
static inline void two_prod({T} c, {T} ch, {T} cl, {T} x, {T} *p, {T} *e)
{{
    {T} t = {_f(float(_SPLIT))} * x;
    {T} xh = t - (t - x);
    {T} xl = x - xh;
    *p = c * x;
    *e = ((ch * xh - *p) + ch * xl + cl * xh) + cl * xl;
}}

/* *ph + *pl = k (xh + xl), k a constant {{hi, lo, halves of hi}}. */
static inline void mul(const {T} k[4], {T} xh, {T} xl, {T} *ph, {T} *pl)
{{
    two_prod(k[0], k[2], k[3], xh, ph, pl);
    *pl += k[0] * xl + k[1] * xh;
    renorm(ph, pl);
}}

/* *ah + *al += bh + bl. */
static inline void add({T} *ah, {T} *al, {T} bh, {T} bl)
{{
    {T} s, e;
    two_sum(*ah, bh, &s, &e);
    e += *al + bl;
    renorm(&s, &e);
    *ah = s;
    *al = e;
}}

/* (*h - *c) += xh + xl: a double-float accumulator whose low part is kept negated, as the
 * compensation of a Kahan sum. */
static inline void accumulate({T} *h, {T} *c, {T} xh, {T} xl)
{{
    {T} t = -*c;
    add(h, &t, xh, xl);
    *c = -t;
}}

/* One step of a chain of sections entirely in double-float, on *xh + *xl (the output replaces
 * it). State i is (s1 - c1, s2 - c2) = (st[i][0] - st[i][2], st[i][1] - st[i][3]). */
static void exact_sections({T} st[][4], const {T} co[][5][4], int n, {T} *xh, {T} *xl)
{{
    int i;
    for (i = 0; i < n; ++i) {{
        const {T} (*c)[4] = co[i];
        {T} x = *xh, xlo = *xl, y, yl, q, ql, p, pl, d, dl;
        mul(c[0], x, xlo, &y, &yl);                    /* y = b0 x + s1 */
        add(&y, &yl, st[i][0], -st[i][2]);
        mul(c[1], x, xlo, &q, &ql);                    /* s1 += Ts (b1 x - a1 y + s2) */
        mul(c[3], y, yl, &p, &pl);
        add(&q, &ql, -p, -pl);
        add(&q, &ql, st[i][1], -st[i][3]);
        mul(TS, q, ql, &d, &dl);
        accumulate(&st[i][0], &st[i][2], d, dl);
        if (c[2][0] != 0.0f || c[4][0] != 0.0f) {{     /* s2 += Ts (b2 x - a2 y) */
            mul(c[2], x, xlo, &q, &ql);
            mul(c[4], y, yl, &p, &pl);
            add(&q, &ql, -p, -pl);
            mul(TS, q, ql, &d, &dl);
            accumulate(&st[i][1], &st[i][3], d, dl);
        }}
        *xh = y;
        *xl = yl;
    }}
}}

/* One step of a chain with float coefficients and increments, and a double-float signal path:
 * the output y = b0 x + (s1 - c1) is formed exactly from *xh + *xl and replaces it; the states
 * are Kahan pairs as in the double code. */
static void sections({T} st[][4], const {T} co[][7], int n, {T} *xh, {T} *xl)
{{
    int i;
    for (i = 0; i < n; ++i) {{
        const {T} *c = co[i];
        {T} x = *xh, p, pe, y, yl;
        two_prod(c[0], c[5], c[6], x, &p, &pe);
        two_sum(p, st[i][0], &y, &yl);
        yl += pe + (c[0] * *xl - st[i][2]);
        renorm(&y, &yl);
        {{
            {T} i1 = TS[0] * (c[1] * x - c[3] * y + st[i][1]) - st[i][2];
            {T} t1 = st[i][0] + i1;
            {T} i2 = TS[0] * (c[2] * x - c[4] * y) - st[i][3];
            {T} t2 = st[i][1] + i2;
            st[i][2] = (t1 - st[i][0]) - i1;
            st[i][3] = (t2 - st[i][1]) - i2;
            st[i][0] = t1;
            st[i][1] = t2;
        }}
        *xh = y;
        *xl = yl;
    }}
}}

void {name}_reset({name}_state *s)
{{
    int i, j;
{resets}
}}

void {name}_init({name}_state *s)
{{
    {name}_reset(s);
}}

{T} {name}_step({name}_state *s, {T} r, {T} y)
{{
    {T} rh = r, rl = 0.0f, v, vl, m, ml, u, ul;
    int pos = s->pos;
    int nxt = pos + 1 < {c.N + 1} ? pos + 1 : 0;
{rf}    two_sum(rh, -y, &v, &vl);                            /* e = H r - y */
    vl += rl;
    mul(FTAP, s->window[pos], s->window_lo[pos], &m, &ml);  /* m = Ts (S + f v[k-N-1]) */
    add(&m, &ml, s->sum, -s->csum);
    mul(TS, m, ml, &m, &ml);
    add(&v, &vl, -m, -ml);                                 /* e - m */
    exact_sections(s->c0, C0, {n_c}, &v, &vl);
    mul(KINV, v, vl, &u, &ul);                             /* v / K */
    sections(s->inv, INV, {n_r}, &u, &ul);
    u += ul;
    {{
        {T} old = s->window[nxt], old_lo = s->window_lo[nxt];
        s->window[pos] = v;
        s->window_lo[pos] = vl;
        s->pos = nxt;
        accumulate(&s->fresh, &s->cfresh, v, vl);
        s->count += 1;
        if (s->count == {c.N}) {{
            s->sum = s->fresh;
            s->csum = s->cfresh;
            s->fresh = 0.0f;
            s->cfresh = 0.0f;
            s->count = 0;
        }} else {{
            accumulate(&s->sum, &s->csum, v, vl);
            accumulate(&s->sum, &s->csum, -old, -old_lo);
        }}
    }}
{tail}
}}
"""
