"""The generic batched RK4 kernel: any model, damper model, sensor chain and law.

One kernel is compiled per structure (model, damper model, sensor layout; every built-in
law in it, chosen by the id in its row, or one user law) from the templates below with
their globals rebound (:func:`raildamp._jit.rebind`), and cached on disk. Plain arrays and
scalars only; no exceptions; the status of each scenario is written to its ``OUT_STATUS``
column.

The RK4 state of a scenario is ``x = (q, q̇, z)`` with ``z = (z_damper, z_sensor, E)``:
the model's coordinates and rates, each damper's own states, the sensor chain's
continuous states and the energy each damper dissipated (``Ė_j = F_j·vr_j``); a damper
or sensor chain addresses its states in ``z`` by offset. Outside the integrator the kernel
keeps only a sampled controller's memory: the accelerations ``q̈`` held from the end of the
previous step (what ``a_body`` is, as in the paper's reading of the selector), the
coefficients held by ``sampled`` evaluation, and the sensor chain's sampled memory.

Scenarios run in blocks of ``LANES`` in lock-step (the lanes): every vector is a row of
one block buffer, row ``r`` of lane ``l`` at ``w[r·LANES + l]`` (:func:`buffer_rows`), and
each piece of a step is a loop over the lanes, so that the pieces written as straight-line
code (a model's lane forms, a block's one built-in law, a stateless damper, the RK4
updates) vectorise across the scenarios, while the others run lane by lane on views of
the lane (docs/architecture.md). A step, as the hand-scheduled quarter-vehicle kernel
(``_kernel``) does it:

1. at a controller sample (every step under ``stage`` evaluation, every controller
   period under ``sampled``): the sensor chain's ``sample``; under ``sampled`` the laws'
   coefficients from the state at the step's start are held;
2. four RK4 stages; at each, the inputs (each delayed by its ``τ_i``), the true
   measurements, what the sensors make of them, the laws (``stage``) or the held
   coefficients (``sampled``), the damper forces, the model's accelerations;
3. at the end: the laws at the new state (with the held acceleration of the step's start),
   the coefficient applied there (the law's, or the held one), the damper forces and the
   accelerations, which become the held ``q̈``; the outputs, the metric sums, the
   divergence check and the history row.

Output columns: the layout of :mod:`raildamp.simulate.columns` (the base columns, then a
sum of squares and a peak per model output, then per damper its energy, ``Σd²``,
``max|d|``, ``ΣF²`` and its counts at ``cmin`` and ``cmax``), as every kernel writes it.
"""

from __future__ import annotations

import math
import re
import threading

import numba

from ..excitation.base import EXC_CHIRP, EXC_SINE
from .._jit import jit, rebind
from .._jit_cache import describe_kernel
from . import _kernel as K
from . import columns as C  # the output columns (one layout for every kernel)
from .columns import (
    DAMP_ENERGY, DAMP_MAX_D, DAMP_N_CMAX, DAMP_N_CMIN, DAMP_SUM_D_SQ, DAMP_SUM_F_SQ,
    N_DAMP_COLS, N_HIST_DAMP, N_SIG_COLS, SIG_MAX, SIG_SUM_SQ,
)


def _placeholder(*args):  # pragma: no cover - rebound per combination
    return 0.0


#: Scenarios a block advances in lock-step (8 doubles fill an AVX-512 register).
LANES = 8


# -- globals rebound per combination (see build) ----------------------------------------------
NQ = 1  #: coordinates
ND = 1  #: dampers
NIN = 1  #: track inputs
NOUT = 1  #: model outputs
NMX = 0  #: the model's extra measurements
NZD = 0  #: states per damper
NZS = 0  #: the sensor chain's continuous states
NRA = 0  #: 1: the true vector ends with each damper's relative acceleration (chains that ask)
REF_D, REF_V, REF_A = 0, 0, 0  #: output indexes of the reference body's y, ẏ, ÿ (-1: none)
ACCEL = _placeholder  #: model accelerations(q, qd, u, ud, force, p, qdd)
OUTPUTS = _placeholder  #: model outputs(q, qd, qdd, u, ud, force, p, out)
MEASURE = _placeholder  #: model measurements(q, qd, qdd, u, ud, p, out)
LAW = _placeholder  #: scalar law c = LAW(d, vr, v_body, a_body, p), run on each damper
VECTOR = False  #: a vector law VLAW(m, p, c) sets every damper at once
VLAW = _placeholder
CLIP = False  #: clip the law's output to [p[0], p[1]] (user laws; NaN → cmin)
DFORCE = _placeholder  #: damper force(c_cmd, d, vr, z, p) -> (F, c_eff)
DDERIV = _placeholder  #: damper derivatives(c_cmd, d, vr, z, p, dz)
ADVANCE_STATES = False  #: the damper advances its own states (DADVANCE), outside the RK4
DADVANCE = _placeholder  #: damper advance(c_a, c_b, d0, vr0, d1, vr1, h, z, iz, p)
SMEASURE = _placeholder  #: sensors measure(m, z, mem, p, out)
SDERIV = _placeholder  #: sensors derivatives(m, z, mem, p, dz)
SSAMPLE = _placeholder  #: sensors sample(m, z, mem, p, step, cmd)
SAMPLES = True  #: the chain's ``sample`` does something (False: perfect sensors)
COMMANDS = False  #: the chain's ``sample`` reads the laws' coefficients of the period
USER_SAMPLE = _placeholder  #: a chain's six-argument sample (see _sample_without_commands)
LAWS = _placeholder  #: the rebound :func:`_laws_template`
DERIV = _placeholder  #: the rebound :func:`_deriv_template`
EXCITE = _placeholder  #: :func:`excite`


@jit(forceinline=True)
def excite(kind, e, inputs, row, t, t_local, inv_half):
    """Track input ``(w, ẇ, ẅ)`` at time ``t`` [s] (``t_local``: since the first sample of
    a sampled row). Sine and chirp are functions of time (a chirp is 0 before it starts);
    a sampled row is interpolated linearly (its slope as the rate, the central second
    difference at the nearest sample as the acceleration) and held at its first sample
    before it starts."""
    amp = e[0]
    if kind == EXC_SINE:
        w = 2.0 * math.pi * e[1]
        s = math.sin(w * t)
        return amp * s, amp * w * math.cos(w * t), -amp * w * w * s
    if kind == EXC_CHIRP:
        if t < 0.0:
            return 0.0, 0.0, 0.0
        rate = (e[2] - e[1]) / e[3]
        phase = 2.0 * math.pi * (e[1] * t + 0.5 * rate * t * t)
        dphase = 2.0 * math.pi * (e[1] + rate * t)
        s = math.sin(phase)
        co = math.cos(phase)
        return amp * s, amp * dphase * co, amp * (2.0 * math.pi * rate * co - dphase * dphase * s)
    n = inputs.shape[1]
    pos = t_local * inv_half
    j = int(math.floor(pos + 0.5))
    if abs(pos - j) < 1e-9:
        pos = float(j)
    if pos <= 0.0:
        y0 = inputs[row, 0]
        return y0, 0.0, 0.0
    i = int(math.floor(pos))
    if i > n - 2:
        i = n - 2
    frac = pos - i
    a = inputs[row, i]
    b = inputs[row, i + 1]
    y = a + frac * (b - a)
    j = min(max(j, 1), n - 1)
    if j + 1 < n:
        acc = (inputs[row, j + 1] - 2.0 * inputs[row, j] + inputs[row, j - 1])
    else:
        acc = (inputs[row, j] - 2.0 * inputs[row, j - 1] + inputs[row, j - 2])
    return y, (b - a) * inv_half, acc * inv_half * inv_half


@jit(forceinline=True)
def _no_advance(c_a, c_b, d0, vr0, d1, vr1, h, z, iz, p):
    """The advance of a damper whose states are RK4 states (never called)."""
    return None


def _sample_without_commands(m, z, iz, mem, p, step, cmd):
    """A chain's ``sample(m, z, iz, mem, p, step)`` written before ``cmd`` existed."""
    USER_SAMPLE(m, z, iz, mem, p, step)


@jit(inline="always", _nrt=False)
def _v(w, row, n, lane):
    """Lane ``lane``'s view of ``n`` rows of the block buffer from ``row`` (what a scalar
    function of a model, damper, sensor chain or law is given)."""
    return w[row * LANES + lane:(row + n) * LANES:LANES]


@jit(inline="always", _nrt=False)
def _to_end(w, row, lane):
    """Lane ``lane``'s view of every row from ``row`` to the buffer's end."""
    return w[row * LANES + lane::LANES]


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
def _sine_sync(e, delays, kg, dt, rot_c, rot_s, sin_u, cos_u):
    """``A·sin``, ``A·cos`` of ``ω(t_kg − τ_i)`` per input: exact at the last multiple of
    ``SINE_RESYNC_STEPS``, then advanced by the step loop's rotations."""
    amp = e[0]
    omega = 2.0 * math.pi * e[1]
    k_sync = kg - kg % K.SINE_RESYNC_STEPS
    for i in range(sin_u.shape[0]):
        phase = omega * (k_sync * dt - delays[i])
        s = amp * math.sin(phase)
        co = amp * math.cos(phase)
        for _ in range(kg - k_sync):
            s, co, _sm, _cm = K._rotate(s, co, rot_c, rot_s)
        sin_u[i] = s
        cos_u[i] = co


def _sine_inputs_template(w, nl):
    """A sine's inputs at the step's start, middle and end (as :func:`excite` gives them)
    from ``A·sin``, ``A·cos`` at its start, which are advanced to its end; input 0's
    acceleration at the end into row ``R_AW``."""
    for i in range(NIN):
        for l in range(nl):
            omega = w[R_OMEGA * LANES + l]
            s = w[(R_SIN + i) * LANES + l]
            co = w[(R_COS + i) * LANES + l]
            se, ce, sm, cm = K._rotate(s, co, w[R_ROT_C * LANES + l], w[R_ROT_S * LANES + l])
            w[(R_U0 + i) * LANES + l] = s
            w[(R_UD0 + i) * LANES + l] = omega * co
            w[(R_UM + i) * LANES + l] = sm
            w[(R_UDM + i) * LANES + l] = omega * cm
            w[(R_U + i) * LANES + l] = se
            w[(R_UD + i) * LANES + l] = omega * ce
            if i == 0:
                w[R_AW * LANES + l] = -omega * omega * se
            w[(R_SIN + i) * LANES + l] = se
            w[(R_COS + i) * LANES + l] = ce


def _inputs_template(kind, e, inputs, row, delays, t, t_local, inv_half, u, ud):
    """Every track input at time ``t``, each delayed by its own ``τ_i``, into ``u``,
    ``ud``; returns input 0's acceleration (for the transmissibility)."""
    aw = 0.0
    for i in range(NIN):
        y, yd, ydd = EXCITE(kind, e, inputs, row, t - delays[i], t_local - delays[i], inv_half)
        u[i] = y
        ud[i] = yd
        if i == 0:
            aw = ydd
    return aw


# -- a model's functions on a lane of the block buffer: the model's own lane forms (a linear
# model's sums, vectorised across the lanes), or its scalar functions on the lane's views
def _accel_adapter(w, lanes, l, oq, oqd, ou, oud, of, op, oout):
    """``accelerations`` of a scalar model on lane ``l``."""
    ACCEL(_v(w, oq, NQ, l), _v(w, oqd, NQ, l), _v(w, ou, NIN, l), _v(w, oud, NIN, l),
          _v(w, of, ND, l), _to_end(w, op, l), _v(w, oout, NQ, l))


def _outputs_adapter(w, lanes, l, oq, oqd, oqdd, ou, oud, of, op, oout):
    """``outputs`` of a scalar model on lane ``l``."""
    OUTPUTS(_v(w, oq, NQ, l), _v(w, oqd, NQ, l), _v(w, oqdd, NQ, l), _v(w, ou, NIN, l),
            _v(w, oud, NIN, l), _v(w, of, ND, l), _to_end(w, op, l), _v(w, oout, NOUT, l))


def _measure_adapter(w, lanes, l, oq, oqd, oqdd, ou, oud, op, oout):
    """``measurements`` of a scalar model on lane ``l``."""
    MEASURE(_v(w, oq, NQ, l), _v(w, oqd, NQ, l), _v(w, oqdd, NQ, l), _v(w, ou, NIN, l),
            _v(w, oud, NIN, l), _to_end(w, op, l), _v(w, oout, max(1, NMX), l))


def _dense_geometry_template(w, nl, oq, oqd, oqh):
    """``(d, vr, v_body, a_body)`` per damper into rows ``R_M`` from every column of the
    geometry rows (row ``R_GR + j·NQ + i`` holds ``R[j, i]``), for every lane at once (the
    lane loop innermost, so that it vectorises; each sum in the order of the columns)."""
    for j in range(ND):
        om = R_M + 4 * j
        for l in range(nl):
            w[om * LANES + l] = 0.0
            w[(om + 1) * LANES + l] = 0.0
            w[(om + 2) * LANES + l] = 0.0
            w[(om + 3) * LANES + l] = 0.0
        for i in range(NQ):
            og = (R_GR + j * NQ + i) * LANES
            ob = (R_GB + j * NQ + i) * LANES
            for l in range(nl):
                g = w[og + l]
                h = w[ob + l]
                w[om * LANES + l] += g * w[(oq + i) * LANES + l]
                w[(om + 1) * LANES + l] += g * w[(oqd + i) * LANES + l]
                w[(om + 2) * LANES + l] += h * w[(oqd + i) * LANES + l]
                w[(om + 3) * LANES + l] += h * w[(oqh + i) * LANES + l]


def _true_block_template(w, nl, oq, oqd, ou, oud):
    """The true measurement vector of lanes ``0:nl`` into rows ``R_M`` (see
    :func:`_true_template`), the damper measurements from the dense geometry rows."""
    GEOMETRY_BLOCK(w, nl, oq, oqd, R_QH)
    if NMX > 0:
        for l in range(nl):
            MEASURE(w, LANES, l, oq, oqd, R_QH, ou, oud, R_PM, R_MX)
        for i in range(NMX):
            for l in range(nl):
                w[(R_M + 4 * ND + i) * LANES + l] = w[(R_MX + i) * LANES + l]
    if NRA > 0:
        for j in range(ND):
            o = (R_M + 4 * ND + NMX + j) * LANES
            for l in range(nl):
                w[o + l] = 0.0
            for i in range(NQ):
                og = (R_GR + j * NQ + i) * LANES
                for l in range(nl):
                    w[o + l] += w[og + l] * w[(R_QH + i) * LANES + l]


def _true_template(w, l, oq, oqd, ou, oud):
    """The true measurement vector of lane ``l`` into rows ``R_M``: ``(d, vr, v_body,
    a_body)`` per damper, then the model's extra measurements, then (for a chain with
    ``needs_relative_acceleration``) each damper's held relative acceleration ``R_j·q̈``
    (the law never sees these)."""
    GEOMETRY(w, LANES, l, oq, oqd, R_QH, R_PM, R_GR, R_GB, R_M)
    if NMX > 0:
        MEASURE(w, LANES, l, oq, oqd, R_QH, ou, oud, R_PM, R_MX)
        for i in range(NMX):
            w[(R_M + 4 * ND + i) * LANES + l] = w[(R_MX + i) * LANES + l]
    if NRA > 0:
        for j in range(ND):
            s = 0.0
            for i in range(NQ):
                s += w[(R_GR + j * NQ + i) * LANES + l] * w[(R_QH + i) * LANES + l]
            w[(R_M + 4 * ND + NMX + j) * LANES + l] = s


def _true_pattern_block_template(w, nl, oq, oqd, ou, oud):
    """The true measurement vector of lanes ``0:nl`` from the model's lane forms (the
    damper measurements from the dense rows first, for a model without its own)."""
    if not LANE_GEOMETRY:
        GEOMETRY_BLOCK(w, nl, oq, oqd, R_QH)
    for l in range(nl):
        TRUE_P(w, l, oq, oqd, ou, oud)


@jit(forceinline=True, _nrt=False)
def _no_geometry(w, lanes, l, oq, oqd, oqh, op, ogr, ogb, om):
    """The damper measurements of a model whose lane forms have none (made apart)."""
    return None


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


def _finish_template(w, l, r, fail, k_done, k0, mem, states, out):
    """Write lane ``l``'s results into row ``r``: its sums, energies, sample count, status
    and failing step (``fail``, 0 if none), and its state to continue from."""
    for i in range(N_COLS):
        out[r, i] = w[(R_ACC + i) * LANES + l]
    base = C.N_OUT + N_SIG_COLS * NOUT
    total = 0.0
    for j in range(ND):
        ej = w[(R_Z + O_E + j) * LANES + l] - w[(R_ENERGY_K0 + j) * LANES + l]
        out[r, base + N_DAMP_COLS * j + DAMP_ENERGY] = ej
        total += ej
    out[r, C.OUT_ENERGY] = total
    out[r, C.OUT_N_SAMPLES] = float(max(0, k_done - k0))
    out[r, C.OUT_STATUS] = C.STATUS_OK if fail == 0 else C.STATUS_DIVERGED
    out[r, C.OUT_FAIL_STEP] = float(fail)
    for i in range(NQ):
        states[r, i] = w[(R_Q + i) * LANES + l]
        states[r, NQ + i] = w[(R_QD + i) * LANES + l]
        states[r, NX + i] = w[(R_QH + i) * LANES + l]
    for i in range(NZ):
        states[r, 2 * NQ + i] = w[(R_Z + i) * LANES + l]
    for j in range(ND):
        states[r, NX + NQ + j] = w[(R_C_HOLD + j) * LANES + l]
    for i in range(mem.shape[0]):
        states[r, NX + NQ + ND + i] = mem[i, l]


def _accumulate_template(w, nl):
    """Add one sample to the metric sums of the live lanes (rows ``R_ACC``: the output
    columns; a dead lane's sums are kept by a select, so the lane loop stays straight)."""
    for l in range(nl):
        live = w[R_ALIVE * LANES + l] != 0.0
        o = R_ACC * LANES + l  # column c of this lane at o + c·LANES
        if REF_D >= 0:
            _add_sq_max(w, o, C.OUT_SUM_Y1_SQ, C.OUT_MAX_Y1, live,
                        w[(R_SIG + REF_D) * LANES + l])
        if REF_V >= 0:
            _add_sq_max(w, o, C.OUT_SUM_V1_SQ, C.OUT_MAX_V1, live,
                        w[(R_SIG + REF_V) * LANES + l])
        if REF_A >= 0:
            _add_sq_max(w, o, C.OUT_SUM_A1_SQ, C.OUT_MAX_A1, live,
                        w[(R_SIG + REF_A) * LANES + l])
        aw = w[R_AW * LANES + l]
        _add(w, o, C.OUT_SUM_AW_SQ, live, aw * aw)
        yw = w[R_U * LANES + l]
        _add(w, o, C.OUT_SUM_YW_SQ, live, yw * yw)
        _add_sq_max(w, o, C.OUT_SUM_D_SQ, C.OUT_MAX_D, live, w[R_M * LANES + l])
        f0 = w[R_F * LANES + l]
        _add(w, o, C.OUT_SUM_F_SQ, live, f0 * f0)
        for i in range(NOUT):
            col = C.N_OUT + N_SIG_COLS * i
            _add_sq_max(w, o, col + SIG_SUM_SQ, col + SIG_MAX, live,
                        w[(R_SIG + i) * LANES + l])
        share = 1.0 / ND
        cmin = w[R_CMIN * LANES + l]
        cmax = w[R_CMAX * LANES + l]
        for j in range(ND):
            col = C.N_OUT + N_SIG_COLS * NOUT + N_DAMP_COLS * j
            _add_sq_max(w, o, col + DAMP_SUM_D_SQ, col + DAMP_MAX_D, live,
                        w[(R_M + 4 * j) * LANES + l])
            fj = w[(R_F + j) * LANES + l]
            _add(w, o, col + DAMP_SUM_F_SQ, live, fj * fj)
            cj = w[(R_C + j) * LANES + l]
            at_min = 1.0 if cj == cmin else 0.0
            at_max = 1.0 if cj == cmax else 0.0
            _add(w, o, col + DAMP_N_CMIN, live, at_min)
            _add(w, o, col + DAMP_N_CMAX, live, at_max)
            _add(w, o, C.OUT_N_CMIN, live, at_min * share)
            _add(w, o, C.OUT_N_CMAX, live, at_max * share)


@jit(forceinline=True, _nrt=False)
def _add(w, o, col, live, x):
    """Add ``x`` to column ``col`` of the lane whose column 0 is at ``w[o]``, if live."""
    i = o + col * LANES
    s = w[i] + x
    w[i] = s if live else w[i]


@jit(forceinline=True, _nrt=False)
def _add_sq_max(w, o, col_sq, col_max, live, x):
    """Add ``x²`` to column ``col_sq`` and raise column ``col_max`` to ``|x|``, if live."""
    _add(w, o, col_sq, live, x * x)
    i = o + col_max * LANES
    m = max(w[i], abs(x))
    w[i] = m if live else w[i]


def _batch_template(lo, hi, pm_all, gr_all, gb_all, pl_all, pd_all, ps_all, delays_all, kind,
                    exc, inputs, rows, dt, k_offset, n_steps, k0, ctrl_steps, sampled, states,
                    hist_every, hist, out, w, mem):
    """Integrate scenario rows ``lo:hi`` for ``n_steps`` RK4 steps (global steps from
    ``k_offset``; samples after chunk-local step ``k0`` enter the sums), in blocks of
    ``LANES`` rows advanced in lock-step (the lanes). Returns 0.

    ``w`` is the block buffer (:func:`buffer_size`): row ``r`` of lane ``l`` at
    ``w[r·LANES + l]``, rows at the fixed offsets ``R_*`` of the structure and the
    model's parameters from ``R_PM`` on, so that the lane loops address one array at
    constant offsets and vectorise; ``mem`` the sensor chain's sampled memory, one column
    per lane. A lane that diverges has its results written at once and goes on from
    rest, unrecorded, until its block ends. Compiled without numba's reference counting
    (``_nrt=False``): every array is the caller's, so views cost no atomic counts in the
    step loop."""
    half = 0.5 * dt
    inv_half = 1.0 / half
    sixth = dt / 6.0
    n_hist = hist.shape[1]
    n_pm = pm_all.shape[1]
    nmem = mem.shape[0]
    is_sine = kind == EXC_SINE
    for i in range(NZ):  # derivatives nobody writes stay 0
        for l in range(LANES):
            w[(R_ZE + i) * LANES + l] = 0.0
            w[(R_Z1 + i) * LANES + l] = 0.0
            w[(R_Z2 + i) * LANES + l] = 0.0
            w[(R_Z3 + i) * LANES + l] = 0.0
            w[(R_Z4 + i) * LANES + l] = 0.0
    for b in range(lo, hi, LANES):
        nl = min(LANES, hi - b)
        pat = True
        # one built-in law and one parameter row for the whole block: the laws run across
        # its lanes at once (NaN equals NaN here: an unused slot)
        uniform = _same_rows(pl_all, b, nl)
        uniform_pd = _same_rows(pd_all, b, nl)
        for l in range(nl):
            r = b + l
            for i in range(n_pm):
                w[(R_PM + i) * LANES + l] = pm_all[r, i]
            for j in range(ND):
                for i in range(NQ):
                    w[(R_GR + j * NQ + i) * LANES + l] = gr_all[r, j, i]
                    w[(R_GB + j * NQ + i) * LANES + l] = gb_all[r, j, i]
            if PATTERN and not ONLY_PATTERN(pm_all[r]):
                pat = False
            for i in range(NQ):
                w[(R_Q + i) * LANES + l] = states[r, i]
                w[(R_QD + i) * LANES + l] = states[r, NQ + i]
                w[(R_QH + i) * LANES + l] = states[r, NX + i]
            for i in range(NZ):
                w[(R_Z + i) * LANES + l] = states[r, 2 * NQ + i]
            for j in range(ND):
                w[(R_C_HOLD + j) * LANES + l] = states[r, NX + NQ + j]
                w[(R_ENERGY_K0 + j) * LANES + l] = states[r, 2 * NQ + O_E + j]
            for i in range(nmem):
                mem[i, l] = states[r, NX + NQ + ND + i]
            for i in range(N_COLS):
                w[(R_ACC + i) * LANES + l] = 0.0
            w[R_ALIVE * LANES + l] = 1.0
            w[R_CMIN * LANES + l] = pl_all[r, 0]
            w[R_CMAX * LANES + l] = pl_all[r, 1]
            bound, a_bound = K.divergence_bounds(K.input_scale(kind, exc[r:r + 1], inputs,
                                                               rows[r:r + 1], 1))
            w[R_BOUND * LANES + l] = bound
            w[R_A_BOUND * LANES + l] = a_bound
            omega = 2.0 * math.pi * exc[r, 1] if is_sine else 0.0
            w[R_OMEGA * LANES + l] = omega
            w[R_ROT_C * LANES + l] = math.cos(omega * half)
            w[R_ROT_S * LANES + l] = math.sin(omega * half)
        n_alive = nl
        k_done = 0
        for k in range(n_steps):
            kg = k_offset + k
            t = kg * dt
            tl = k * dt
            k_done = k + 1
            hold = sampled and kg % ctrl_steps == 0
            # the inputs at the step's start, middle and end (each stage time once); a sine
            # advanced by exact rotations as in the quarter kernel, from sin/cos taken at
            # every SINE_RESYNC_STEPS-th global step (a chunk repeats the same rotations)
            if is_sine:
                if k == 0 or kg % K.SINE_RESYNC_STEPS == 0:
                    for l in range(nl):
                        _sine_sync(exc[b + l], delays_all[b + l], kg, dt,
                                   w[R_ROT_C * LANES + l], w[R_ROT_S * LANES + l],
                                   _v(w, R_SIN, NIN, l), _v(w, R_COS, NIN, l))
                SINE_INPUTS(w, nl)
            else:
                for l in range(nl):
                    r = b + l
                    INPUTS(kind, exc[r], inputs, rows[r], delays_all[r], t, tl, inv_half,
                           _v(w, R_U0, NIN, l), _v(w, R_UD0, NIN, l))
                    INPUTS(kind, exc[r], inputs, rows[r], delays_all[r], t + half, tl + half,
                           inv_half, _v(w, R_UM, NIN, l), _v(w, R_UDM, NIN, l))
                    w[R_AW * LANES + l] = INPUTS(kind, exc[r], inputs, rows[r], delays_all[r],
                                                 t + dt, tl + dt, inv_half, _v(w, R_U, NIN, l),
                                                 _v(w, R_UD, NIN, l))
            if hold or (SAMPLES and not sampled):  # perfect sensors sample nothing
                if PATTERN and pat:
                    TRUE_PB(w, nl, R_Q, R_QD, R_U0, R_UD0)
                else:
                    TRUE_BLOCK(w, nl, R_Q, R_QD, R_U0, R_UD0)
                for l in range(nl):
                    r = b + l
                    if COMMANDS:  # what the laws commanded from the outputs held until now
                        if sampled:
                            for j in range(ND):
                                w[(R_C_CMD + j) * LANES + l] = w[(R_C_HOLD + j) * LANES + l]
                        else:
                            LAWS(w, l, R_Z, pl_all[r], ps_all[r], mem[:, l], R_C_CMD)
                    SSAMPLE(_v(w, R_M, NMT, l), _v(w, R_Z, NZ, l), ND * NZD, mem[:, l],
                            ps_all[r], kg, _v(w, R_C_CMD, ND, l))
                    if hold:
                        LAWS(w, l, R_Z, pl_all[r], ps_all[r], mem[:, l], R_C_HOLD)
            # RK4; the rate of q at a stage is that stage's q̇ (kept as v2, v3 for the sum).
            # Each stage is evaluated by one compiled call on the stage rows (R_SQ, R_SQD,
            # R_SZ; inputs R_UE, R_UDE; rates out in R_AE, R_ZE): the model, laws and
            # dampers are compiled once, not once per stage
            _copy_rows(w, nl, R_Q, R_SQ, NQ)
            _copy_rows(w, nl, R_QD, R_SQD, NQ)
            _copy_rows(w, nl, R_Z, R_SZ, NZ)
            _stage(w, nl, pat, uniform, uniform_pd, b, sampled, pl_all, pd_all, ps_all, mem,
                   R_U0, R_UD0, 0.0, R_A1, R_Z1)
            STAGE(w, nl, R_QD, R_A1, R_Z1, half, R_VQ)
            _stage(w, nl, pat, uniform, uniform_pd, b, sampled, pl_all, pd_all, ps_all, mem,
                   R_UM, R_UDM, half, R_A2, R_Z2)
            STAGE(w, nl, R_SQD, R_A2, R_Z2, half, R_V2)
            _stage(w, nl, pat, uniform, uniform_pd, b, sampled, pl_all, pd_all, ps_all, mem,
                   R_UM, R_UDM, half, R_A3, R_Z3)
            STAGE(w, nl, R_SQD, R_A3, R_Z3, dt, R_V3)
            _stage(w, nl, pat, uniform, uniform_pd, b, sampled, pl_all, pd_all, ps_all, mem,
                   R_U, R_UD, dt, R_A4, R_Z4)
            for i in range(NQ):
                for l in range(nl):
                    o = i * LANES + l
                    w[R_Q * LANES + o] = w[R_Q * LANES + o] + sixth * (
                        w[R_QD * LANES + o] + 2.0 * (w[R_V2 * LANES + o] + w[R_V3 * LANES + o])
                        + w[R_SQD * LANES + o])
                    w[R_QD * LANES + o] = w[R_QD * LANES + o] + sixth * (
                        w[R_A1 * LANES + o] + 2.0 * (w[R_A2 * LANES + o] + w[R_A3 * LANES + o])
                        + w[R_A4 * LANES + o])
            for i in range(NZ):
                for l in range(nl):
                    o = i * LANES + l
                    w[R_Z * LANES + o] = w[R_Z * LANES + o] + sixth * (
                        w[R_Z1 * LANES + o] + 2.0 * (w[R_Z2 * LANES + o] + w[R_Z3 * LANES + o])
                        + w[R_Z4 * LANES + o])
            # end of step: the law at the new state with the held acceleration of the step's
            # start, the coefficient applied there, the new held acceleration
            if PATTERN and pat:
                TRUE_PB(w, nl, R_Q, R_QD, R_U, R_UD)
            else:
                TRUE_BLOCK(w, nl, R_Q, R_QD, R_U, R_UD)
            if sampled:
                for j in range(ND):
                    for l in range(nl):
                        w[(R_C + j) * LANES + l] = w[(R_C_HOLD + j) * LANES + l]
            else:
                LAWS_BLOCK(w, nl, b, R_Z, pl_all, ps_all, mem, R_C, uniform)
            if ADVANCE_STATES:  # the damper's states along the accepted motion
                for l in range(nl):
                    for j in range(ND):
                        DADVANCE(w[(R_C0 + j) * LANES + l], w[(R_C + j) * LANES + l],
                                 w[(R_M0 + 4 * j) * LANES + l], w[(R_M0 + 4 * j + 1) * LANES + l],
                                 w[(R_M + 4 * j) * LANES + l], w[(R_M + 4 * j + 1) * LANES + l],
                                 dt, _v(w, R_Z, NZ, l), j * NZD, pd_all[b + l])
            FORCES_BLOCK(w, nl, b, R_Z, pd_all, R_Z1, False, 0.0, uniform_pd)
            if PATTERN and pat:
                for l in range(nl):
                    ACCEL_P(w, LANES, l, R_Q, R_QD, R_U, R_UD, R_F, R_PM, R_QH)
                for l in range(nl):
                    OUTPUTS_P(w, LANES, l, R_Q, R_QD, R_QH, R_U, R_UD, R_F, R_PM, R_SIG)
            else:
                for l in range(nl):
                    ACCEL_L(w, LANES, l, R_Q, R_QD, R_U, R_UD, R_F, R_PM, R_QH)
                for l in range(nl):
                    OUTPUTS_L(w, LANES, l, R_Q, R_QD, R_QH, R_U, R_UD, R_F, R_PM, R_SIG)
            # divergence: a NaN fails every comparison; a lane that failed has its results
            # written now and goes on from rest, unrecorded
            failed = False
            for l in range(nl):
                bound = w[R_BOUND * LANES + l]
                a_bound = w[R_A_BOUND * LANES + l]
                ok = True
                for i in range(NQ):
                    o = i * LANES + l
                    ok = ok & (abs(w[R_Q * LANES + o]) < bound) & (
                        abs(w[R_QD * LANES + o]) < bound) & (abs(w[R_QH * LANES + o]) < a_bound)
                w[R_OK * LANES + l] = 1.0 if ok else 0.0
                failed = failed | (not ok)
            if failed:
                for l in range(nl):
                    if w[R_ALIVE * LANES + l] != 0.0 and w[R_OK * LANES + l] == 0.0:
                        FINISH(w, l, b + l, kg + 1, k + 1, k0, mem, states, out)
                        w[R_ALIVE * LANES + l] = 0.0
                        n_alive -= 1
                        for i in range(NQ):
                            w[(R_Q + i) * LANES + l] = 0.0
                            w[(R_QD + i) * LANES + l] = 0.0
                            w[(R_QH + i) * LANES + l] = 0.0
                        for i in range(NZ):
                            w[(R_Z + i) * LANES + l] = 0.0
                        for i in range(nmem):
                            mem[i, l] = 0.0
                if n_alive == 0:
                    break
            if k + 1 == k0:  # the metric window starts: energy from here
                for j in range(ND):
                    for l in range(nl):
                        w[(R_ENERGY_K0 + j) * LANES + l] = w[(R_Z + O_E + j) * LANES + l]
            if k + 1 > k0:
                ACCUMULATE(w, nl)
            if hist_every > 0 and (k + 1) % hist_every == 0:
                hr = (k + 1) // hist_every - 1
                if hr < n_hist:
                    for l in range(nl):
                        if w[R_ALIVE * LANES + l] != 0.0:
                            r = b + l
                            hist[r, hr, 0] = t + dt
                            for i in range(NOUT):
                                hist[r, hr, 1 + i] = w[(R_SIG + i) * LANES + l]
                            for j in range(ND):  # columns.HISTORY_DAMPER_SIGNALS
                                o = 1 + NOUT + N_HIST_DAMP * j
                                hist[r, hr, o] = w[(R_CEFF + j) * LANES + l]
                                hist[r, hr, o + 1] = w[(R_C + j) * LANES + l]
                                hist[r, hr, o + 2] = w[(R_F + j) * LANES + l]
                                hist[r, hr, o + 3] = w[(R_M + 4 * j) * LANES + l]
                                hist[r, hr, o + 4] = w[(R_M + 4 * j + 1) * LANES + l]
        for l in range(nl):
            if w[R_ALIVE * LANES + l] != 0.0:
                FINISH(w, l, b + l, 0, k_done, k0, mem, states, out)
    return 0


# the pieces each kernel is made of (rebound per structure in build)
INPUTS = _placeholder
GEOMETRY = _placeholder  #: damper measurements on a lane: the dense rows, or the model's
TRUE_BLOCK = _placeholder  #: the true measurements of a block's lanes (dense geometry)
GEOMETRY_BLOCK = _placeholder
TRUE_P = _placeholder  #: the true measurements of a lane from the model's lane forms
TRUE_PB = _placeholder  #: TRUE_P on a block's lanes
LANE_GEOMETRY = False  #: the model's lane forms give the damper measurements
ACCEL_L = _placeholder  #: the model's accelerations on a lane (its scalar function)
OUTPUTS_L = _placeholder
ACCEL_P = _placeholder  #: the model's lane forms (a linear model's sums over its pattern)
OUTPUTS_P = _placeholder
PATTERN = False  #: the model has lane forms (ONLY_PATTERN tells when a row fits them)
ONLY_PATTERN = _placeholder
FORCES = _placeholder
FORCES_BLOCK = _placeholder  #: the damper forces of a block's lanes
STAGE = _placeholder
STAGE_DERIV = _placeholder  #: the derivatives at a stage (a compiled call)
_stage = _placeholder  #: one RK4 stage: inputs in, STAGE_DERIV, rates out
SINE_INPUTS = _placeholder
FINISH = _placeholder
ACCUMULATE = _placeholder
LAWS_BLOCK = _placeholder  #: the laws of a block (across its lanes, or lane by lane)
LANE_LAWS = _placeholder  #: the lane chain of the built-in laws (a compiled call)
LANE_LAWS_OK = False  #: the kernel runs the built-in laws (not a user's)
PERFECT = False  #: perfect sensors (their measure is a copy)
LAW_ID = -1  #: a link's law id (the lane chain)
LAW_ID_SLOT = 0  #: where a built-in law's row holds its id (control.dispatch)
KERNEL = _placeholder  #: a link's law
NEXT = _placeholder  #: the next link

#: The rows of the block buffer (:func:`buffer_rows`), rebound per structure.
ROW_NAMES = ("R_Q", "R_QD", "R_Z", "R_SQ", "R_SQD", "R_SZ", "R_A1", "R_A2", "R_A3", "R_A4",
             "R_Z1", "R_Z2", "R_Z3", "R_Z4", "R_V2", "R_V3", "R_VQ", "R_QH", "R_C_HOLD", "R_C",
             "R_F", "R_U", "R_UD", "R_MX", "R_M", "R_MM", "R_SIG", "R_ENERGY_K0", "R_U0",
             "R_UD0", "R_UM", "R_UDM", "R_CEFF", "R_M0", "R_C0", "R_ZW", "R_SIN", "R_COS",
             "R_C_CMD", "R_ALIVE", "R_OK", "R_BOUND", "R_A_BOUND", "R_OMEGA", "R_ROT_C",
             "R_ROT_S", "R_AW", "R_CMIN", "R_CMAX", "R_CL", "R_UE", "R_UDE", "R_AE", "R_ZE",
             "R_ACC", "R_GR", "R_GB", "R_PM")
R_Q = R_QD = R_Z = R_SQ = R_SQD = R_SZ = R_A1 = R_A2 = R_A3 = R_A4 = 0
R_Z1 = R_Z2 = R_Z3 = R_Z4 = R_V2 = R_V3 = R_VQ = R_QH = R_C_HOLD = R_C = 0
R_F = R_U = R_UD = R_MX = R_M = R_MM = R_SIG = R_ENERGY_K0 = R_U0 = 0
R_UD0 = R_UM = R_UDM = R_CEFF = R_M0 = R_C0 = R_ZW = R_SIN = R_COS = 0
R_C_CMD = R_ALIVE = R_OK = R_BOUND = R_A_BOUND = R_OMEGA = R_ROT_C = 0
R_ROT_S = R_AW = R_CMIN = R_CMAX = R_CL = R_UE = R_UDE = R_AE = R_ZE = 0
R_ACC = R_GR = R_GB = R_PM = 0
NZ = 1  #: z's length: the damper states, the sensor states, each damper's energy
O_E = 0  #: where the energies start in z
NX = 2  #: the RK4 state's length (q, q̇, z)
NM = 4  #: the measured vector's length
NMT = 4  #: the true vector's length
N_COLS = 1  #: output columns


@jit(forceinline=True)
def _always(p):
    """Every row fits a model's lane forms that have no guard."""
    return True


# -- building -----------------------------------------------------------------------------------
_KERNELS: dict[tuple, object] = {}
_LOCK = threading.Lock()


def _safe(name: str) -> str:
    return re.sub(r"[^0-9A-Za-z]+", "_", name).strip("_")


def buffer_rows(sizes: dict[str, int]) -> dict[str, int]:
    """The first row of each vector of the block buffer (:data:`ROW_NAMES`, in that
    order), from a structure's sizes (:func:`layout`); the model's parameters from
    ``R_PM`` to the end."""
    nq, nz, nd, nin = sizes["nq"], sizes["nx"] - 2 * sizes["nq"], sizes["nd"], sizes["nin"]
    lengths = {"R_Q": nq, "R_QD": nq, "R_Z": nz, "R_SQ": nq, "R_SQD": nq, "R_SZ": nz,
               "R_A1": nq, "R_A2": nq, "R_A3": nq, "R_A4": nq, "R_Z1": nz, "R_Z2": nz,
               "R_Z3": nz, "R_Z4": nz, "R_V2": nq, "R_V3": nq, "R_VQ": nq, "R_QH": nq,
               "R_C_HOLD": nd, "R_C": nd, "R_F": nd, "R_U": nin, "R_UD": nin,
               "R_MX": max(1, sizes["nmx"]), "R_M": sizes["nmt"], "R_MM": sizes["nm"],
               "R_SIG": sizes["nout"], "R_ENERGY_K0": nd, "R_U0": nin, "R_UD0": nin,
               "R_UM": nin, "R_UDM": nin, "R_CEFF": nd, "R_M0": sizes["nm"], "R_C0": nd,
               "R_ZW": nz, "R_SIN": nin, "R_COS": nin, "R_C_CMD": nd,
               "R_CL": nd, "R_UE": nin, "R_UDE": nin, "R_AE": nq, "R_ZE": nz,
               "R_ACC": sizes["n_out"], "R_GR": nd * nq, "R_GB": nd * nq, "R_PM": 0}
    rows, row = {}, 0
    for name in ROW_NAMES:
        rows[name] = row
        row += lengths.get(name, 1)
    return rows


def buffer_size(sizes: dict[str, int], n_model_parameters: int) -> int:
    """Length of the block buffer of one call of a generic kernel (``LANES`` per row)."""
    return (buffer_rows(sizes)["R_PM"] + max(1, n_model_parameters)) * LANES


def layout(model, damper, sensors) -> dict[str, int]:
    """Sizes of a combination: the state, output and history widths."""
    nq, nd = len(model.coordinates), len(model.dampers)
    nm = 4 * nd + len(model.measurement_signals)
    nra = 1 if getattr(sensors, "needs_relative_acceleration", False) else 0
    nzd, nzs = damper.n_states, sensors.n_states(nm)
    nmem = max(1, sensors.n_memory(nm))
    nx = 2 * nq + nd * nzd + nzs + nd
    nout = len(model.output_signals)
    return {"nq": nq, "nd": nd, "nin": len(model.inputs), "nout": nout,
            "nmx": len(model.measurement_signals), "nm": nm, "nra": nra,
            "nmt": nm + nra * nd, "nzd": nzd, "nzs": nzs,
            "nmem": nmem, "nx": nx, "n_state": nx + nq + nd + nmem,
            "n_out": C.N_OUT + N_SIG_COLS * nout + N_DAMP_COLS * nd,
            "n_hist": 1 + nout + N_HIST_DAMP * nd}


def source_key(func) -> str | None:
    """A short hash of the source file that defines ``func`` (a compiled piece of a model,
    law, damper or sensor chain), or None when it has no file (then its kernels are not
    cached on disk: a changed function would be served stale)."""
    import hashlib
    from pathlib import Path

    code = getattr(getattr(func, "py_func", func), "__code__", None)
    path = Path(code.co_filename) if code is not None else None
    if path is None or not path.is_file():
        return None
    return hashlib.sha256(path.read_bytes()).hexdigest()[:12]


def _part_key(part, funcs) -> str | None:
    """``""`` for raildamp's own pieces (its cache folder is keyed by its source), a source
    hash for a user's, None for one that cannot be cached."""
    if getattr(part, "builtin", False):
        return ""
    keys = [source_key(f) for f in funcs if f is not None]
    if any(k is None for k in keys):
        return None
    # the module too: one source imported from two paths is two modules, and a cached
    # kernel refers to its functions by module
    names = [f"{getattr(f, 'py_func', f).__module__}.{getattr(f, 'py_func', f).__qualname__}"
             for f in funcs if f is not None]
    return "".join(k for k in keys if k is not None) + ",".join(names) + getattr(part, "name", "")


def _with_commands(sample, jitted: bool):
    """A chain's ``sample`` with the seven arguments the kernel passes: as it is, or a
    six-argument one (``cmd`` unused) wrapped."""
    import inspect

    py = getattr(sample, "py_func", sample)
    if len(inspect.signature(py).parameters) != 6:
        return sample
    wrapped = rebind(_sample_without_commands, _safe(f"{py.__qualname__}_cmd"),
                     USER_SAMPLE=sample)
    return jit(wrapped, cache=False, forceinline=True) if jitted else wrapped


def build(model, law, damper, sensors):
    """The compiled batch kernel of one combination, made once per process and cached on
    disk (a user's model, law, damper or sensor chain by the hash of its source file;
    one without a file is compiled in every process)."""
    import hashlib

    from ..control import UserLaw
    from ..control.base import list_laws
    from ..control.dispatch import LAW_ID_SLOT, law_of_row
    from ..control.vector import VectorLaw

    user = isinstance(law, (UserLaw, VectorLaw))
    law_key = ("user", id(law.kernel)) if user else ("builtin",)
    key = (id(model), law_key, damper.key(), sensors.key(), type(damper), type(sensors))
    with _LOCK:
        if key in _KERNELS:
            return _KERNELS[key]
        parts = [_part_key(model, (model.accelerations, model.outputs, model.measurements)),
                 "" if not user else _part_key(None, (law.kernel,)),
                 _part_key(damper, (damper.force, damper.derivatives, damper.advance)),
                 _part_key(sensors, (sensors.measure, sensors.derivatives, sensors.sample))]
        cache = all(p is not None for p in parts)
        jitted = not numba.config.DISABLE_JIT
        sizes = layout(model, damper, sensors)
        refs = [model.output_index(n) if n else -1 for n in model.reference_outputs]
        # a model with generated functions names them by a hash of their source
        name = (f"gen_{model.name}{getattr(model, 'variant', '')}"
                f"{getattr(model, 'kernel_key', '')}_{law.name if user else 'laws'}_"
                f"{damper.key()}_{sensors.key()}")
        if cache and any(parts):  # a user's piece: its source hash names the kernel
            name += "_" + hashlib.sha256("".join(parts).encode()).hexdigest()[:12]
        name = _safe(name)
        fixed = dict(NQ=sizes["nq"], ND=sizes["nd"], NIN=sizes["nin"], NOUT=sizes["nout"],
                     NMX=sizes["nmx"], NZD=sizes["nzd"], NZS=sizes["nzs"],
                     NRA=sizes["nra"],
                     REF_D=refs[0], REF_V=refs[1], REF_A=refs[2], ACCEL=model.accelerations,
                     OUTPUTS=model.outputs, MEASURE=model.measurements or _placeholder,
                     DFORCE=damper.force, DDERIV=damper.derivatives,
                     ADVANCE_STATES=bool(damper.advances_states),
                     DADVANCE=damper.advance if damper.advances_states else _no_advance,
                     SMEASURE=sensors.measure,
                     SDERIV=sensors.derivatives, SSAMPLE=_with_commands(sensors.sample, jitted),
                     SAMPLES=not sensors.is_perfect,
                     COMMANDS=bool(getattr(sensors, "needs_commands", False)), EXCITE=excite)
        if isinstance(law, VectorLaw):
            fixed.update(VECTOR=True, VLAW=law.kernel, LAW=_placeholder)
        elif user:
            fixed.update(VECTOR=False, LAW=law.kernel, CLIP=True)
        else:  # every built-in law, by the id in its row (one kernel for all)
            fixed.update(VECTOR=False, LAW=law_of_row(), CLIP=False)

        def make(template, suffix, inline=True, **more):
            fixed.update(more)
            py = rebind(template, f"{name}_{suffix}", **fixed)
            if not jitted:
                return py
            return jit(py, cache=cache, forceinline=inline, _nrt=False)

        what = ("every built-in law" if not user else f"the law {law.name!r}")
        chain = sensors.key()
        chain = f" ({chain})" if chain != sensors.name else ""
        describe_kernel(f"{name}_batch", f"{model.name} model, {what}, {damper.name} damper, "
                                         f"{sensors.name} sensors{chain}")
        nz = sizes["nx"] - 2 * sizes["nq"]
        fixed.update(buffer_rows(sizes), NZ=nz, O_E=nz - sizes["nd"], NX=sizes["nx"],
                     NM=sizes["nm"], NMT=sizes["nmt"], N_COLS=sizes["n_out"])
        inputs = make(_inputs_template, "inputs")
        # the model on a lane: its scalar functions on the lane's views, and its lane forms
        # where it has them (a linear model's sums, which vectorise across the lanes)
        accel_l = make(_accel_adapter, "accel_l")
        outputs_l = make(_outputs_adapter, "outputs_l")
        measure_l = make(_measure_adapter, "measure_l") if sizes["nmx"] else _placeholder
        geometry_block = make(_dense_geometry_template, "geometry")
        true = make(_true_block_template, "true", GEOMETRY_BLOCK=geometry_block,
                    MEASURE=measure_l)
        lane = getattr(model, "lane_functions", None)
        lane = lane() if lane is not None else None
        if lane is not None:
            own = lane.get("damper_measurements")
            true_p = make(_true_template, "true_p", GEOMETRY=own or _no_geometry,
                          MEASURE=lane.get("measurements") or measure_l)
            true_p = make(_true_pattern_block_template, "true_pb", TRUE_P=true_p,
                          LANE_GEOMETRY=own is not None)
            fixed.update(PATTERN=True, ACCEL_P=lane["accelerations"],
                         OUTPUTS_P=lane["outputs"],
                         ONLY_PATTERN=lane.get("only_pattern") or _always)
        else:
            true_p = _placeholder
            fixed.update(PATTERN=False, ACCEL_P=_placeholder, OUTPUTS_P=_placeholder,
                         ONLY_PATTERN=_always)
        fixed.update(TRUE_BLOCK=true, TRUE_PB=true_p, ACCEL_L=accel_l, OUTPUTS_L=outputs_l,
                     INPUTS=inputs)
        laws = make(_laws_template, "laws")
        if not user:  # the built-in laws across a block's lanes: a chain of lane loops,
            # compiled once and called (not inlined: it would be five copies of every law)
            link = make(_lane_law_end, "lane_law_end")
            for built_in in reversed(list_laws()):
                link = make(_lane_law_link_template, f"lane_law_{built_in.law_id}",
                            LAW_ID=built_in.law_id, KERNEL=built_in.kernel, NEXT=link)
            lane_laws = make(_lane_laws_template, "lane_laws", inline=False, NEXT=link)
        else:
            lane_laws = _placeholder
        laws_block = make(_laws_block_template, "laws_block", LAWS=laws, LANE_LAWS=lane_laws,
                          LANE_LAWS_OK=not user, PERFECT=bool(sensors.is_perfect),
                          LAW_ID_SLOT=LAW_ID_SLOT)
        forces = make(_forces_template, "forces")
        forces_block = make(_forces_block_template, "forces_block", FORCES=forces)
        deriv = make(_deriv_template, "deriv", LAWS=laws, LAWS_BLOCK=laws_block,
                     FORCES_BLOCK=forces_block)
        stage_deriv = make(_stage_deriv_template, "stage_deriv", inline=False, DERIV=deriv)
        stage_eval = make(_stage_template, "stage_eval", STAGE_DERIV=stage_deriv)
        stage = make(_stage_state_template, "stage")
        sine = make(_sine_inputs_template, "sine")
        finish = make(_finish_template, "finish")
        acc = make(_accumulate_template, "acc")
        kernel = make(_batch_template, "batch", inline=False, _stage=stage_eval, STAGE=stage,
                      SINE_INPUTS=sine, FINISH=finish, ACCUMULATE=acc)
        _KERNELS[key] = kernel
        return kernel
