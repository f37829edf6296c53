"""One RK4 stage of the generic engine on the lanes of the block buffer: the laws (lane by
lane, or a block's one built-in law across its lanes through the lane chain of the
built-in laws), the damper forces and state derivatives, the derivatives of the whole
state (:func:`_deriv_template`) and the compiled call that evaluates a stage on the stage
rows; the next stage's state.
"""

from __future__ import annotations

import math

from .._jit import jit
from ._generic_slots import (
    ACCEL_L, ACCEL_P, ADVANCE_STATES, CLIP, DADVANCE, DDERIV, DERIV, DFORCE, FORCES,
    FORCES_BLOCK, KERNEL, LANES, LANE_LAWS, LANE_LAWS_OK, LAW, LAWS, LAWS_BLOCK, LAW_ID,
    LAW_ID_SLOT, ND, NEXT, NIN, NM, NMT, NQ, NZ, NZD, NZS, PATTERN, PERFECT, R_AE, R_C, R_C0,
    R_CEFF, R_CL, R_C_HOLD, R_F, R_M, R_M0, R_MM, R_PM, R_Q, R_QD, R_SQ, R_SQD, R_SZ, R_UDE,
    R_UE, R_Z, R_ZE, R_ZW, SDERIV, SMEASURE, STAGE_DERIV, TRUE_BLOCK, TRUE_PB, VECTOR, VLAW, _v,
)


def _laws_template(w, l, oz, pl, ps, mem, oc):
    """The coefficients every damper's law sets on lane ``l`` from the measured vector,
    into rows ``oc``."""
    SMEASURE(_v(w, R_M, NMT, l), _v(w, oz, NZ, l), ND * NZD, mem, ps, _v(w, R_MM, NM, l))
    if VECTOR:
        c = _v(w, oc, ND, l)
        VLAW(_v(w, R_MM, NM, l), pl, c)
        for j in range(ND):
            v = c[j]
            v = v if v > pl[0] else pl[0]
            c[j] = v if v < pl[1] else pl[1]
    else:
        for j in range(ND):
            o = (R_MM + 4 * j) * LANES + l
            v = LAW(w[o], w[o + LANES], w[o + 2 * LANES], w[o + 3 * LANES], pl)
            if CLIP:
                v = v if v > pl[0] else pl[0]
                v = v if v < pl[1] else pl[1]
            w[(oc + j) * LANES + l] = v


def _lane_law_end(w, nl, law_id, p):
    """The end of the lane chain of built-in laws: no law has this id (NaN, as the scalar
    chain gives)."""
    for j in range(ND):
        for l in range(nl):
            w[(R_CL + j) * LANES + l] = math.nan


def _lane_law_link_template(w, nl, law_id, p):
    """One link of the lane chain: this law on every damper of lanes ``0:nl`` (one law
    and one parameter row for the block: the loop over the lanes vectorises the law's
    selects) if the id is its own, else the next link."""
    if law_id == LAW_ID:
        for j in range(ND):
            for l in range(nl):
                o = (R_MM + 4 * j) * LANES + l
                w[(R_CL + j) * LANES + l] = KERNEL(w[o], w[o + LANES], w[o + 2 * LANES],
                                                   w[o + 3 * LANES], p)
    else:
        NEXT(w, nl, law_id, p)


def _lane_laws_template(w, nl, law_id, p):
    """The lane chain's head: the built-in law ``law_id`` on lanes ``0:nl`` into rows
    ``R_CL``."""
    NEXT(w, nl, law_id, p)


def _laws_block_template(w, nl, b, oz, pl_all, ps_all, mem, oc, uniform):
    """The coefficients every damper's law sets on lanes ``0:nl`` (rows ``b + l``), into
    rows ``oc``: a block that runs one built-in law with one parameter row (``uniform``)
    runs it across its lanes at once; any other, lane by lane."""
    if LANE_LAWS_OK and uniform:
        if PERFECT:  # the perfect chain's measure is a copy
            for i in range(NM):
                for l in range(nl):
                    w[(R_MM + i) * LANES + l] = w[(R_M + i) * LANES + l]
        else:
            for l in range(nl):
                SMEASURE(_v(w, R_M, NMT, l), _v(w, oz, NZ, l), ND * NZD, mem[:, l],
                         ps_all[b + l], _v(w, R_MM, NM, l))
        LANE_LAWS(w, nl, int(pl_all[b, LAW_ID_SLOT]), pl_all[b])
        for j in range(ND):
            for l in range(nl):
                w[(oc + j) * LANES + l] = w[(R_CL + j) * LANES + l]
    else:
        for l in range(nl):
            LAWS(w, l, oz, pl_all[b + l], ps_all[b + l], mem[:, l], oc)


def _forces_template(w, l, oz, pd, odz, rates, hs):
    """Damper forces (rows ``R_F``) and effective coefficients (``R_CEFF``) of lane ``l``
    from the commanded coefficients (``R_C``); with ``rates``, the damper states'
    derivatives and the dissipated power into rows ``odz``.

    A damper that advances its own states (``ADVANCE_STATES``): at a stage ``hs`` after
    the step's start, the force is that of the step's starting states (rows ``oz``: they
    are not RK4 states, so every stage holds them) advanced by ``hs`` into rows ``R_ZW``
    along the motion from the step's start (``R_M0``, law ``R_C0``, kept at the first
    stage) to this stage."""
    for j in range(ND):
        d = w[(R_M + 4 * j) * LANES + l]
        vr = w[(R_M + 4 * j + 1) * LANES + l]
        cj = w[(R_C + j) * LANES + l]
        iz = j * NZD
        if ADVANCE_STATES and hs > 0.0:
            for i in range(NZD):
                w[(R_ZW + iz + i) * LANES + l] = w[(oz + iz + i) * LANES + l]
            zw = _v(w, R_ZW, NZ, l)
            DADVANCE(w[(R_C0 + j) * LANES + l], cj, w[(R_M0 + 4 * j) * LANES + l],
                     w[(R_M0 + 4 * j + 1) * LANES + l], d, vr, hs, zw, iz, pd)
            f, ce = DFORCE(cj, d, vr, zw, iz, pd)
        else:
            f, ce = DFORCE(cj, d, vr, _v(w, oz, NZ, l), iz, pd)
        w[(R_F + j) * LANES + l] = f
        w[(R_CEFF + j) * LANES + l] = ce
        if rates:
            if ADVANCE_STATES:
                if hs == 0.0:  # the first stage: the step's start
                    w[(R_M0 + 4 * j) * LANES + l] = d
                    w[(R_M0 + 4 * j + 1) * LANES + l] = vr
                    w[(R_C0 + j) * LANES + l] = cj
            else:
                DDERIV(cj, d, vr, _v(w, oz, NZ, l), iz, pd, _v(w, odz, NZ, l))
            w[(odz + ND * NZD + NZS + j) * LANES + l] = f * vr


def _forces_block_template(w, nl, b, oz, pd_all, odz, rates, hs, uniform_pd):
    """:func:`_forces_template` on lanes ``0:nl`` (rows ``b + l``): a damper without states
    and with one parameter row for the block runs across its lanes at once."""
    if NZD == 0 and not ADVANCE_STATES and uniform_pd:
        pd = pd_all[b]
        for j in range(ND):
            for l in range(nl):
                d = w[(R_M + 4 * j) * LANES + l]
                vr = w[(R_M + 4 * j + 1) * LANES + l]
                f, ce = DFORCE(w[(R_C + j) * LANES + l], d, vr, w, 0, pd)
                w[(R_F + j) * LANES + l] = f
                w[(R_CEFF + j) * LANES + l] = ce
                if rates:
                    w[(odz + NZS + j) * LANES + l] = f * vr
    else:
        for l in range(nl):
            FORCES(w, l, oz, pd_all[b + l], odz, rates, hs)


def _deriv_template(w, nl, pat, uniform, uniform_pd, b, oq, oqd, oz, ou, oud, sampled, pl_all, pd_all,
                    ps_all, mem, oa, odz, hs):
    """The derivatives of lanes ``0:nl`` (rows ``b + l`` of the batch) at one RK4 stage
    ``hs`` after the step's start, from the state in rows ``oq``, ``oqd``, ``oz`` and the
    inputs in ``ou``, ``oud``: ``q̈`` into rows ``oa``, ``ż`` into rows ``odz`` (``q̇`` is
    the rate of ``q``). Each piece is its own loop over the lanes: the model's lane forms
    (``pat``: every lane fits them) vectorise across the lanes, while a law's or a
    damper's branches run lane by lane."""
    if PATTERN and pat:
        TRUE_PB(w, nl, oq, oqd, ou, oud)
    else:
        TRUE_BLOCK(w, nl, oq, oqd, ou, oud)
    if sampled:
        for j in range(ND):
            for l in range(nl):
                w[(R_C + j) * LANES + l] = w[(R_C_HOLD + j) * LANES + l]
    else:
        LAWS_BLOCK(w, nl, b, oz, pl_all, ps_all, mem, R_C, uniform)
    FORCES_BLOCK(w, nl, b, oz, pd_all, odz, True, hs, uniform_pd)
    if PATTERN and pat:
        for l in range(nl):
            ACCEL_P(w, LANES, l, oq, oqd, ou, oud, R_F, R_PM, oa)
    else:
        for l in range(nl):
            ACCEL_L(w, LANES, l, oq, oqd, ou, oud, R_F, R_PM, oa)
    if NZS > 0:
        for l in range(nl):
            SDERIV(_v(w, R_M, NMT, l), _v(w, oz, NZ, l), ND * NZD, mem[:, l], ps_all[b + l],
                   _v(w, odz, NZ, l))


def _stage_deriv_template(w, nl, pat, uniform, uniform_pd, b, sampled, pl_all, pd_all,
                          ps_all, mem, hs):
    """:func:`_deriv_template` on the stage rows (a compiled call, made once)."""
    DERIV(w, nl, pat, uniform, uniform_pd, b, R_SQ, R_SQD, R_SZ, R_UE, R_UDE, sampled, pl_all,
          pd_all, ps_all, mem, R_AE, R_ZE, hs)


def _stage_state_template(w, nl, ov, oa, odz, h, okeep):
    """The next stage's state ``x + h·k`` of lanes ``0:nl``: ``q + h·v``, ``q̇ + h·a``,
    ``z + h·ż`` into the stage rows; the rate ``v`` used is kept in row ``okeep`` (``v``
    may be the stage's ``q̇`` itself: read before written)."""
    for i in range(NQ):
        for l in range(nl):
            vi = w[(ov + i) * LANES + l]
            w[(okeep + i) * LANES + l] = vi
            w[(R_SQ + i) * LANES + l] = w[(R_Q + i) * LANES + l] + h * vi
            w[(R_SQD + i) * LANES + l] = w[(R_QD + i) * LANES + l] + h * w[(oa + i) * LANES + l]
    for i in range(NZ):
        for l in range(nl):
            w[(R_SZ + i) * LANES + l] = w[(R_Z + i) * LANES + l] + h * w[(odz + i) * LANES + l]


@jit(forceinline=True, _nrt=False)
def _same_rows(rows, b, nl):
    """True when rows ``b + 1 … b + nl − 1`` equal row ``b`` (NaN equal to NaN: an unused
    slot)."""
    for l in range(1, nl):
        for i in range(rows.shape[1]):
            x = rows[b + l, i]
            y = rows[b, i]
            if x != y and not (x != x and y != y):
                return False
    return True


@jit(forceinline=True, _nrt=False)
def _copy_rows(w, nl, source, target, n):
    """Rows ``source:source + n`` of lanes ``0:nl`` into rows ``target:target + n``."""
    for i in range(n):
        for l in range(nl):
            w[(target + i) * LANES + l] = w[(source + i) * LANES + l]


def _stage_template(w, nl, pat, uniform, uniform_pd, b, sampled, pl_all, pd_all, ps_all, mem,
                    ou, oud, hs, oa, oz):
    """One RK4 stage on the stage rows: the inputs of rows ``ou``, ``oud`` in, the compiled
    call, the rates out into rows ``oa`` (``q̈``) and ``oz`` (``ż``)."""
    _copy_rows(w, nl, ou, R_UE, NIN)
    _copy_rows(w, nl, oud, R_UDE, NIN)
    STAGE_DERIV(w, nl, pat, uniform, uniform_pd, b, sampled, pl_all, pd_all, ps_all, mem, hs)
    _copy_rows(w, nl, R_AE, oa, NQ)
    _copy_rows(w, nl, R_ZE, oz, NZ)


@jit(forceinline=True)
def _no_advance(c_a, c_b, d0, vr0, d1, vr1, h, z, iz, p):
    """The advance of a damper whose states are RK4 states (never called)."""
    return None
