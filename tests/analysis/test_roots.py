"""Characteristic roots of delay loops: Lambert W, the designed poles, Padé models."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import lambertw

import smithpred as sp

from .blocks import block_smith_loop_gain, integrator_delay


def _match(expected, found, tol):
    """Every expected root has a distinct found root within tol (greedy pairing)."""
    found = list(found)
    for e in expected:
        j = int(np.argmin([abs(f - e) for f in found]))
        assert abs(found[j] - e) < tol, (e, found)
        found.pop(j)


@settings(max_examples=10)
@given(K=st.floats(0.5, 10.0), L=st.floats(0.05, 1.0))
def test_lambert_w_roots(K, L):
    # closed form: s + K e^(-Ls) = 0 has the roots s = W_k(-K L)/L (all branches k); the
    # rightmost come from k = 0, -1 (and ±1, ±2 next)
    roots = sp.rightmost_roots(sp.feedback(integrator_delay(K, L)), n=6)
    ref = np.array([lambertw(-K * L, k) / L for k in range(-4, 5)])
    ref = ref[np.argsort(-ref.real)][:6]
    assert roots.size == 6
    _match(ref, roots, 1e-8 * (1 + np.abs(ref).max()))


def test_hidden_root_dropped_unless_asked():
    # docs/math/smith-predictor.md: the realisation of the 2.3.1 loop has the roots
    # {0 (hidden), -1, -1}; its
    # characteristic function is s (s + 1)^2 exactly (the delays cancel in the nominal case)
    P, Cv = block_smith_loop_gain()
    loop = sp.feedback(P * Cv)
    np.testing.assert_allclose(sp.rightmost_roots(loop, n=4), [-1.0, -1.0], atol=1e-6)
    with_hidden = sp.rightmost_roots(loop, n=4, keep_hidden=True)
    np.testing.assert_allclose(with_hidden, [0.0, -1.0, -1.0], atol=1e-6)


@pytest.mark.parametrize("fixture", ["design_232", "design_233"])
def test_rigid_nominal_loop_has_exactly_the_designed_poles(fixture, request):
    # nominal rigid plant 20/s e^(-0.2 s), no inverse filter: T0 = C0/(s + C0) e^(-Td s) and the
    # closed-loop poles are -a (double) and the free poles (docs/math/internal-model-design.md)
    design = request.getfixturevalue(fixture)
    loop = sp.velocity_loop(sp.tf([20.0], [1.0, 0.0]) * sp.delay(0.2),
                            sp.SmithPredictor(design, 20.0))
    expected = np.sort_complex(np.asarray(design.closed_loop_poles, dtype=complex))
    roots = sp.rightmost_roots(loop, n=len(expected) + 2)
    assert roots.size == len(expected)
    _match(expected, roots, 1e-5)


def test_flexible_nominal_loop_tends_to_the_designed_poles(design_232, arm):
    # with the flexible arm and R̂ε^(-1): as ε -> 0 the roots tend to the designed poles (-1.75
    # double, -0.75; the double pole splits like sqrt(ε)), and the plant's resonances
    # -ζω ± jω sqrt(1 - ζ²) (ω0 = 95, ζ0 = 0.15; ω1 = 125, ζ1 = 0.06) are roots as well
    # (cancelled by R̂0^(-1) in r -> y, visible in d -> y). Below ε ~ 1e-5 the loop's gains
    # ~1/ε² make its transfer matrix too ill-conditioned to tell poles from hidden modes.
    designed = np.array([-0.75, -1.75, -1.75])
    errors = []
    for eps in (1e-3, 1e-4):
        loop = sp.velocity_loop(arm, sp.SmithPredictor(design_232, 20.0, modes_hat=arm, eps=eps))
        roots = sp.rightmost_roots(loop, n=7)
        slow = np.sort(roots.real[:3])[::-1]
        errors.append(np.max(np.abs(slow - np.sort(designed)[::-1])))
        resonances = [-w * z + 1j * w * np.sqrt(1 - z * z) for w, z in ((95, 0.15), (125, 0.06))]
        _match([*resonances, *np.conj(resonances)], roots[3:], 1e-6)
    assert errors[0] / errors[1] == pytest.approx(np.sqrt(10.0), rel=0.2)   # ~ sqrt(1e-3/1e-4)
    assert errors[1] < 0.07


@pytest.mark.parametrize(("K", "Td"), [(30.0, 0.3), (12.0, 0.1)])
def test_mismatched_flexible_loop_against_pade(K, Td, cv_233, arm):
    # independent reference: eigenvalues of the order-10 Padé model (accurate for |s| Td << 10)
    loop = sp.velocity_loop(arm.with_parameters(K=K, Td=Td), cv_233)
    roots = sp.rightmost_roots(loop, n=4)
    eig = np.linalg.eigvals(loop.pade(10).A)
    eig = eig[np.abs(eig) > 1e-6]
    assert roots.size == 4
    _match(eig[np.argsort(-eig.real)][:3], roots, 1e-5)   # the rightmost Padé ones are found
    _match(roots, eig, 1e-5)                               # and every root found is one


def test_rational_system_roots_are_its_poles():
    sys = sp.tf([1.0], [1.0, 6.0, 11.0, 6.0])
    np.testing.assert_allclose(sp.rightmost_roots(sys, n=3), [-1.0, -2.0, -3.0], atol=1e-9)


def test_bad_arguments():
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.rightmost_roots(integrator_delay(1.0, 1.0), n=0)
    with pytest.raises(sp.errors.InvalidParameterError):
        sp.rightmost_roots(integrator_delay(1.0, 1.0), degree=2)


def test_exact_window_roots_have_no_hidden_zero():
    # the 2.3.1 loop with the exact moving integral: roots {-1, -1} only, even with keep_hidden
    # (the lowered window's root at 0 is known, not a root of the system)
    P, _ = block_smith_loop_gain()
    loop = sp.feedback(P * sp.SmithPredictor(sp.design.constant_rejection(1.0, 0.2), 20.0).Cv)
    np.testing.assert_allclose(sp.rightmost_roots(loop, n=4, keep_hidden=True), [-1.0, -1.0],
                               atol=1e-6)


@settings(max_examples=8, deadline=None)
@given(margin=st.floats(min_value=-1e-4, max_value=1e-4).filter(lambda m: abs(m) > 1e-12))
def test_root_near_zero_of_a_loop_with_a_window(margin):
    """x' = −a x − ∫_{t−1}^t x: χ(s) = s + a + M_1(s), entire. With a = −1 + margin the root
    near 0 is s ≈ −margin/(1 + M_1'(0)) = −2·margin — a true root the refinement must find
    (the lowered window's own root at 0 used to swallow it), checked against mpmath."""
    import mpmath as mp

    a = -1.0 + margin
    loop = sp.feedback(sp.tf([1], [1, 0]), a + sp.moving_integral(1.0))
    roots = sp.rightmost_roots(loop, n=3)
    with mp.workdps(40):
        f = lambda s: s + mp.mpf(a) + (-mp.expm1(-s) / s if s != 0 else 1)  # noqa: E731
        near = complex(mp.findroot(f, mp.mpf(-2 * margin)))
        far = complex(mp.findroot(f, mp.mpf(-1.79)))
    assert roots[0] == pytest.approx(near, rel=1e-6)
    assert np.sign(roots[0].real) == -np.sign(margin)     # the verdict follows the true root
    assert roots[1] == pytest.approx(far, rel=1e-12)
    if abs(near) > 2e-6:   # the verdict's axis band is 1e-6 wide (roots inside are marginal)
        assert sp.is_stable(loop) == (margin > 0)
