"""Interconnection of DelayLTI systems, all in state space (``docs/math/delay-systems.md``).

Every connection is built from three exact operations on the LFT form: block-diagonal
:func:`append` (states, inputs, outputs and delays stacked), static input/output maps, and
closing a static feedback ``u = v + K y`` (:func:`static_feedback`). No polynomials are
multiplied, so interconnections of high order stay well conditioned.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .._checks import real_number
from ..errors import (
    DimensionMismatchError,
    IllPosedLoopError,
    InvalidParameterError,
    UnsupportedOperationError,
)
from .construct import as_delay_lti
from .system import DelayLTI

__all__ = [
    "append",
    "series",
    "parallel",
    "feedback",
    "hstack",
    "vstack",
    "select",
    "scale",
    "static_feedback",
    "invert",
    "connect",
]


def _bd(*mats: np.ndarray) -> np.ndarray:
    """Block-diagonal matrix of 2-D blocks (empty blocks keep their rows or columns)."""
    out = np.zeros((sum(m.shape[0] for m in mats), sum(m.shape[1] for m in mats)))
    r = c = 0
    for m in mats:
        out[r:r + m.shape[0], c:c + m.shape[1]] = m
        r, c = r + m.shape[0], c + m.shape[1]
    return out


def _systems(name: str, systems: Any) -> list[DelayLTI]:
    """At least one system, each coerced to a DelayLTI."""
    if isinstance(systems, str | bytes) or not hasattr(systems, "__iter__"):
        raise InvalidParameterError("systems", systems, f"{name} needs a sequence of systems")
    s = [as_delay_lti(x) for x in systems]
    if not s:
        raise DimensionMismatchError(f"{name} needs at least one system")
    return s


def _names_list(name: str, value: Any, pairs: bool = False) -> list:
    """A list of signal names (or of (source, destination) name pairs)."""
    if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
        raise InvalidParameterError(name, value, "must be a sequence")
    items = list(value)
    ok = (lambda x: isinstance(x, tuple | list) and len(x) == 2
          and all(isinstance(n, str) for n in x)) if pairs else (lambda x: isinstance(x, str))
    if not all(ok(x) for x in items):
        what = "(source, destination) pairs of signal names" if pairs else "signal names"
        raise InvalidParameterError(name, value, f"must be a sequence of {what}")
    return items


def append(*systems: Any) -> DelayLTI:
    """Block-diagonal stack: inputs and outputs of all systems side by side, no coupling."""
    s = [as_delay_lti(x) for x in systems]
    if not s:
        raise DimensionMismatchError("append needs at least one system")
    if len(s) == 1:
        return s[0]
    return DelayLTI(
        A=_bd(*(x.A for x in s)),
        B1=_bd(*(x.B1 for x in s)),
        B2=_bd(*(x.B2 for x in s)),
        C1=_bd(*(x.C1 for x in s)),
        C2=_bd(*(x.C2 for x in s)),
        D11=_bd(*(x.D11 for x in s)),
        D12=_bd(*(x.D12 for x in s)),
        D21=_bd(*(x.D21 for x in s)),
        D22=_bd(*(x.D22 for x in s)),
        tau=np.concatenate([x.tau for x in s]),
        distributed=tuple(f for x in s for f in x.distributed),
        input_names=_joined([x.input_names for x in s]),
        output_names=_joined([x.output_names for x in s]),
    )


def _joined(names: list[tuple[str, ...] | None]) -> tuple[str, ...] | None:
    if any(n is None for n in names):
        return None
    flat = tuple(n for group in names for n in group)
    return flat if len(set(flat)) == len(flat) else None


def io_map(sys: DelayLTI, left: np.ndarray | None = None, right: np.ndarray | None = None,
           input_names: Any = None, output_names: Any = None) -> DelayLTI:
    """``left @ sys @ right`` for static matrices: ``left`` mixes outputs, ``right`` inputs."""
    left = np.eye(sys.noutputs) if left is None else np.atleast_2d(np.asarray(left, float))
    right = np.eye(sys.ninputs) if right is None else np.atleast_2d(np.asarray(right, float))
    if left.shape[1] != sys.noutputs or right.shape[0] != sys.ninputs:
        raise DimensionMismatchError(
            f"cannot map a {sys.shape} system with left {left.shape} and right {right.shape}"
        )
    return DelayLTI(
        A=sys.A, B1=sys.B1 @ right, B2=sys.B2, C1=left @ sys.C1, C2=sys.C2,
        D11=left @ sys.D11 @ right, D12=left @ sys.D12, D21=sys.D21 @ right, D22=sys.D22,
        tau=sys.tau, input_names=input_names, output_names=output_names,
        distributed=sys.distributed,
    )


def select(sys: DelayLTI, rows: Sequence[int], cols: Sequence[int]) -> DelayLTI:
    """Sub-system with the given output rows and input columns (names kept)."""
    left = np.eye(sys.noutputs)[list(rows)]
    right = np.eye(sys.ninputs)[:, list(cols)]
    names_in = None if sys.input_names is None else tuple(sys.input_names[c] for c in cols)
    names_out = None if sys.output_names is None else tuple(sys.output_names[r] for r in rows)
    if names_in is not None and len(set(names_in)) != len(names_in):
        names_in = None
    if names_out is not None and len(set(names_out)) != len(names_out):
        names_out = None
    return io_map(sys, left, right, names_in, names_out)


def scale(sys: Any, k: float) -> DelayLTI:
    """``k · sys`` for a scalar ``k`` (names kept)."""
    s = as_delay_lti(sys)
    return io_map(s, real_number("k", k) * np.eye(s.noutputs), None, s.input_names, s.output_names)


def static_feedback(sys: DelayLTI, K: np.ndarray) -> DelayLTI:
    """Close ``u = v + K y`` around ``sys``; the result maps ``v`` to ``y``.

    Raises
    ------
    IllPosedLoopError
        If ``I - D11 K`` is singular (an unsolvable delay-free algebraic loop).
    """
    K = np.atleast_2d(np.asarray(K, float))
    if K.shape != (sys.ninputs, sys.noutputs):
        raise DimensionMismatchError(
            f"feedback matrix has shape {K.shape}; a {sys.shape} system needs "
            f"{(sys.ninputs, sys.noutputs)}"
        )
    m = np.eye(sys.noutputs) - sys.D11 @ K
    if sys.noutputs and np.linalg.cond(m) > 1e12:
        raise IllPosedLoopError(
            "the feedback connection has an algebraic loop with I - D·K singular "
            f"(cond = {np.linalg.cond(m):.3g}); add dynamics or change the gains"
        )
    E = np.linalg.inv(m) if sys.noutputs else m
    KE = K @ E
    F = np.eye(sys.ninputs) + KE @ sys.D11
    return DelayLTI(
        A=sys.A + sys.B1 @ KE @ sys.C1,
        B1=sys.B1 @ F,
        B2=sys.B2 + sys.B1 @ KE @ sys.D12,
        C1=E @ sys.C1,
        C2=sys.C2 + sys.D21 @ KE @ sys.C1,
        D11=E @ sys.D11,
        D12=E @ sys.D12,
        D21=sys.D21 @ F,
        D22=sys.D22 + sys.D21 @ KE @ sys.D12,
        tau=sys.tau,
        input_names=sys.input_names,
        output_names=sys.output_names,
        distributed=sys.distributed,
    )


def series(*systems: Any) -> DelayLTI:
    """Series connection, first system first: ``series(G1, G2) = G2 · G1``."""
    s = _systems("series", systems)
    result = s[0]
    for nxt in s[1:]:
        result = _series2(result, nxt)
    return result


def _series2(first: DelayLTI, second: DelayLTI) -> DelayLTI:
    if _is_scalar_gain(first) and second.ninputs != 1:
        first = _kI(first.D11[0, 0], second.ninputs)
    if _is_scalar_gain(second) and first.noutputs != 1:
        second = _kI(second.D11[0, 0], first.noutputs)
    if second.ninputs != first.noutputs:
        raise DimensionMismatchError(
            f"series connection: the first system has {first.noutputs} output(s) but the second "
            f"has {second.ninputs} input(s)"
        )
    both = append(first, second)
    n1u, n1y, n2u, n2y = first.ninputs, first.noutputs, second.ninputs, second.noutputs
    K = np.zeros((n1u + n2u, n1y + n2y))
    K[n1u:, :n1y] = np.eye(n1y)
    closed = static_feedback(both, K)
    left = np.hstack([np.zeros((n2y, n1y)), np.eye(n2y)])
    right = np.vstack([np.eye(n1u), np.zeros((n2u, n1u))])
    return io_map(closed, left, right, first.input_names, second.output_names)


def _is_scalar_gain(sys: DelayLTI) -> bool:
    return sys.shape == (1, 1) and sys.nstates == 0 and sys.ndelays == 0


def _kI(k: float, n: int) -> DelayLTI:
    """The scalar gain ``k`` acting on ``n`` channels."""
    from .construct import gain

    return gain(k * np.eye(n))


def parallel(a: Any, b: Any, sign: float = 1.0) -> DelayLTI:
    """``a + sign · b`` (same input and output sizes; a scalar gain is broadcast)."""
    sign = real_number("sign", sign)
    sa, sb = as_delay_lti(a), as_delay_lti(b)
    sa, sb = _gain_like(sa, sb), _gain_like(sb, sa)
    if sa.shape != sb.shape:
        raise DimensionMismatchError(
            f"parallel connection of systems with shapes {sa.shape} and {sb.shape}"
        )
    both = append(sa, sb)
    ny, nu = sa.shape
    left = np.hstack([np.eye(ny), sign * np.eye(ny)])
    right = np.vstack([np.eye(nu), np.eye(nu)])
    same_in = sa.input_names if sa.input_names == sb.input_names else None
    same_out = sa.output_names if sa.output_names == sb.output_names else None
    return io_map(both, left, right, same_in, same_out)


def _gain_like(g: DelayLTI, other: DelayLTI) -> DelayLTI:
    """A scalar static gain next to a square MIMO system becomes ``k·I``."""
    if _is_scalar_gain(g) and other.shape != (1, 1) and other.noutputs == other.ninputs:
        return _kI(g.D11[0, 0], other.noutputs)
    return g


def feedback(G: Any, H: Any = 1.0, sign: float = -1.0) -> DelayLTI:
    """Feedback connection ``y = G (v + sign · H y)``; the default is negative unity feedback.

    Exact for delays anywhere in ``G`` or ``H``.

    Examples
    --------
    >>> import numpy as np, smithpred as sp
    >>> K, L = 2.0, 0.3
    >>> T = sp.feedback(K * sp.delay(L) * sp.tf([1], [1, 0]))
    >>> w = 1.5
    >>> ref = K * np.exp(-1j * w * L) / (1j * w + K * np.exp(-1j * w * L))
    >>> bool(abs(T.frequency_response([w])[0] - ref) < 1e-12)
    True
    """
    sign = real_number("sign", sign)
    g, h = as_delay_lti(G), as_delay_lti(H)
    if h.shape == (1, 1) and g.noutputs == g.ninputs and g.noutputs > 1:
        h = _gain_like(h, g)
    if h.ninputs != g.noutputs or h.noutputs != g.ninputs:
        raise DimensionMismatchError(
            f"feedback: G has shape {g.shape}, so H must have shape {(g.ninputs, g.noutputs)}; "
            f"got {h.shape}"
        )
    both = append(g, h)
    nu, ny = g.ninputs, g.noutputs
    K = np.zeros((nu + ny, ny + nu))
    K[:nu, ny:] = sign * np.eye(nu)
    K[nu:, :ny] = np.eye(ny)
    closed = static_feedback(both, K)
    left = np.hstack([np.eye(ny), np.zeros((ny, nu))])
    right = np.vstack([np.eye(nu), np.zeros((ny, nu))])
    return io_map(closed, left, right, g.input_names, g.output_names)


def hstack(systems: Sequence[Any]) -> DelayLTI:
    """``[G1, G2, ...]``: same outputs, inputs side by side (outputs are summed)."""
    s = _systems("hstack", systems)
    ny = s[0].noutputs
    if any(x.noutputs != ny for x in s):
        counts = [x.noutputs for x in s]
        raise DimensionMismatchError(f"hstack needs equal output counts; got {counts}")
    both = append(*s)
    left = np.hstack([np.eye(ny)] * len(s))
    names_in = _joined([x.input_names for x in s])
    return io_map(both, left, None, names_in, s[0].output_names)


def vstack(systems: Sequence[Any]) -> DelayLTI:
    """``[G1; G2; ...]``: same inputs, outputs stacked."""
    s = _systems("vstack", systems)
    nu = s[0].ninputs
    if any(x.ninputs != nu for x in s):
        counts = [x.ninputs for x in s]
        raise DimensionMismatchError(f"vstack needs equal input counts; got {counts}")
    both = append(*s)
    right = np.vstack([np.eye(nu)] * len(s))
    names_out = _joined([x.output_names for x in s])
    return io_map(both, None, right, s[0].input_names, names_out)


def invert(sys: Any) -> DelayLTI:
    """Inverse of a square rational system with invertible ``D``.

    Raises
    ------
    UnsupportedOperationError
        If the system has delays (the inverse of a delay is a prediction): build the loop with
        :func:`feedback` instead.
    """
    s = as_delay_lti(sys)
    if not s.is_rational:
        raise UnsupportedOperationError(
            f"cannot invert a system with delays {s.delays}: its inverse would need e^(+tau s) "
            "(a prediction); build the loop with smithpred.feedback instead"
        )
    if s.noutputs != s.ninputs:
        raise DimensionMismatchError(f"only square systems can be inverted; shape is {s.shape}")
    if np.linalg.cond(s.D11) > 1e12:
        raise UnsupportedOperationError(
            "cannot invert a strictly proper (or singular-D) system: the inverse is improper"
        )
    Di = np.linalg.inv(s.D11)
    return DelayLTI(
        A=s.A - s.B1 @ Di @ s.C1, B1=s.B1 @ Di, B2=s.B2, C1=-Di @ s.C1, C2=s.C2,
        D11=Di, D12=s.D12, D21=s.D21, D22=s.D22, tau=s.tau, distributed=s.distributed,
        input_names=s.output_names, output_names=s.input_names,
    )


def connect(blocks: Sequence[Any], connections: Sequence[tuple[str, str]],
            inputs: Sequence[str], outputs: Sequence[str]) -> DelayLTI:
    """Interconnect named blocks, like MATLAB's ``connect``.

    Parameters
    ----------
    blocks : sequence of DelayLTI
        Systems with distinct ``input_names``/``output_names``. An input name may appear on
        several blocks (they share the signal).
    connections : sequence of (source, destination)
        ``("y", "e")`` adds output ``y`` into input ``e`` (several sources into one input add up);
        prefix the source with ``-`` to subtract (``("-y", "e")``). An output and an input with
        the same name are connected automatically.
    inputs, outputs : sequence of str
        External inputs (block input names; an external signal adds to whatever is connected
        there) and outputs (block output names) of the result.

    Examples
    --------
    >>> import smithpred as sp
    >>> P = sp.tf([1], [1, 0]).with_names(["u"], ["y"])
    >>> C = sp.gain(2.0, ["e"], ["u"])
    >>> T = sp.connect([P, C], [("-y", "e")], inputs=["e"], outputs=["y"])
    >>> abs(T.evaluate(0.0))
    1.0
    """
    s = _systems("connect", blocks)
    connections = _names_list("connections", connections, pairs=True)
    inputs = _names_list("inputs", inputs)
    outputs = _names_list("outputs", outputs)
    for b in s:
        if b.input_names is None or b.output_names is None:
            raise DimensionMismatchError("every block given to connect must name its signals")
    big = append(*[b.with_names([f"{i}:{n}" for n in b.input_names],
                                [f"{i}:{n}" for n in b.output_names]) for i, b in enumerate(s)])
    in_names = [n for b in s for n in b.input_names]
    out_names = [n for b in s for n in b.output_names]
    if len(set(out_names)) != len(out_names):
        raise DimensionMismatchError(f"output names must be unique across blocks: {out_names}")
    uniq_in = list(dict.fromkeys(in_names))
    share = np.zeros((len(in_names), len(uniq_in)))
    for row, name in enumerate(in_names):
        share[row, uniq_in.index(name)] = 1.0
    shared = io_map(big, None, share, tuple(uniq_in), tuple(out_names))
    K = np.zeros((len(uniq_in), len(out_names)))
    for name in set(uniq_in) & set(out_names):
        K[uniq_in.index(name), out_names.index(name)] = 1.0
    for src, dst in connections:
        sign = -1.0 if src.startswith("-") else 1.0
        src = src.lstrip("+-")
        if src not in out_names:
            raise DimensionMismatchError(f"connection source {src!r} is not a block output")
        if dst not in uniq_in:
            raise DimensionMismatchError(f"connection destination {dst!r} is not a block input")
        if src == dst and sign > 0:
            continue  # already connected by name
        K[uniq_in.index(dst), out_names.index(src)] += sign
    closed = static_feedback(shared, K)
    for name in inputs:
        if name not in uniq_in:
            raise DimensionMismatchError(f"external input {name!r} is not a block input")
    for name in outputs:
        if name not in out_names:
            raise DimensionMismatchError(f"external output {name!r} is not a block output")
    rows = [out_names.index(n) for n in outputs]
    cols = [uniq_in.index(n) for n in inputs]
    return select(closed, rows, cols).with_names(tuple(inputs), tuple(outputs))
