"""The steps of the block-tridiagonal (2 x 2 blocks) joint-force solve that the O(N) chain
recursions share: the ground dynamics (:func:`snakepath.model.kernels.forward_dynamics_rows`),
the swimming robot's (:mod:`snakepath.model.water_kernels`) and the Moreau-Jean responses
(:mod:`snakepath.fast.moreau_kernels`). Each solve builds its own blocks and right-hand sides;
these kernels, inlined into it, do the elimination and the back-substitution. Symmetric blocks
are passed as ``(a11, a12, a22)``.
"""

from __future__ import annotations

from .._jit import kernel

_inline = kernel(inline="always")  # small leaves, inlined in Numba IR


@_inline
def _eliminate(B11, B12, B22, p11, p12, p22, D11, D12, D22, R1, R2, r1, r2):
    """One forward-elimination step of the block-tridiagonal (2 x 2) joint-force system, shared
    by the ground, water and Moreau chain solves: ``X = B P``; returns ``(D - X B, R - X r)`` as
    ``(D11, D12, D22, R1, R2)``, with ``B`` the symmetric block coupling the previous joint, ``P``
    its pivot's inverse and ``r`` its eliminated right-hand side."""
    X11 = B11 * p11 + B12 * p12
    X12 = B11 * p12 + B12 * p22
    X21 = B12 * p11 + B22 * p12
    X22 = B12 * p12 + B22 * p22
    return (
        D11 - (X11 * B11 + X12 * B12),
        D12 - (X11 * B12 + X12 * B22),
        D22 - (X21 * B12 + X22 * B22),
        R1 - (X11 * r1 + X12 * r2),
        R2 - (X21 * r1 + X22 * r2),
    )


@_inline
def _back(B11, B12, B22, f1, f2, R1, R2):
    """One back-substitution step of the same system: ``R - B f`` as ``(R1, R2)``, with ``B`` the
    symmetric block coupling the next joint and ``f`` that joint's force, already solved."""
    return R1 - (B11 * f1 + B12 * f2), R2 - (B12 * f1 + B22 * f2)


@_inline
def _times2(p11, p12, p22, R1, R2):
    """The symmetric 2 x 2 block ``(p11, p12, p22)`` times ``(R1, R2)``: a joint's force from its
    pivot's inverse and its right-hand side."""
    return p11 * R1 + p12 * R2, p12 * R1 + p22 * R2


@_inline
def _inverse2(D11, D12, D22):
    """The inverse ``(p11, p12, p22)`` of the symmetric 2 x 2 block ``(D11, D12, D22)``."""
    det = D11 * D22 - D12 * D12
    return D22 / det, -D12 / det, D11 / det
