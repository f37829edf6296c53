"""The generic batched RK4 kernel: any model, damper model, sensor chain and law.

One kernel is compiled per structure (model, damper model, sensor layout; every built-in
law in it, chosen by the id in its row, or one user law) from the templates below with
their globals rebound (:func:`raildamp._jit.rebind`), and cached on disk. Plain arrays and
scalars only; no exceptions; the status of each scenario is written to its ``OUT_STATUS``
column.

The RK4 state of a scenario is ``x = (q, q̇, z)`` with ``z = (z_damper, z_sensor, E)``:
the model's coordinates and rates, each damper's own states, the sensor chain's
continuous states and the energy each damper dissipated (``Ė_j = F_j·vr_j``). The three
parts are separate arrays (a slice of an array costs a reference count in compiled code,
at every stage), and a damper or sensor chain addresses its states in ``z`` by offset. Outside the integrator the kernel
keeps only a sampled controller's memory: the accelerations ``q̈`` held from the end of the
previous step (what ``a_body`` is, as in the paper's reading of the selector), the
coefficients held by ``sampled`` evaluation, and the sensor chain's sampled memory.

A step, as the hand-scheduled quarter-vehicle kernel (``_kernel``) does it:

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
from ..models._linear import _dense_dot, dense_damper_measurements
from . import _kernel as K
from . import columns as C  # the output columns (one layout for every kernel)
from .columns import (
    DAMP_ENERGY, DAMP_MAX_D, DAMP_N_CMAX, DAMP_N_CMIN, DAMP_SUM_D_SQ, DAMP_SUM_F_SQ,
    N_DAMP_COLS, N_SIG_COLS, SIG_MAX, SIG_SUM_SQ,
)


def _placeholder(*args):  # pragma: no cover - rebound per combination
    return 0.0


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


@jit(forceinline=True, _nrt=False)
def _stage_state(q, qd, z, v, a, dz, h, v_keep, sq, sqd, sz):
    """The next stage's state ``x + h·k``: ``q + h·v``, ``q̇ + h·a``, ``z + h·ż``; the rate
    ``v`` used is kept in ``v_keep`` (``v`` may be ``sqd`` itself: read before written)."""
    for i in range(q.shape[0]):
        vi = v[i]
        v_keep[i] = vi
        sq[i] = q[i] + h * vi
        sqd[i] = qd[i] + h * a[i]
    for i in range(z.shape[0]):
        sz[i] = z[i] + h * dz[i]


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


@jit(forceinline=True, _nrt=False)
def _sine_inputs(omega, rot_c, rot_s, sin_u, cos_u, u0, ud0, um, udm, u, ud):
    """A sine's inputs at the step's start, middle and end (as :func:`excite` gives them)
    from ``A·sin``, ``A·cos`` at its start, which are advanced to its end; returns input
    0's acceleration at the end."""
    aw = 0.0
    for i in range(sin_u.shape[0]):
        s = sin_u[i]
        co = cos_u[i]
        se, ce, sm, cm = K._rotate(s, co, rot_c, rot_s)
        u0[i] = s
        ud0[i] = omega * co
        um[i] = sm
        udm[i] = omega * cm
        u[i] = se
        ud[i] = omega * ce
        if i == 0:
            aw = -omega * omega * se
        sin_u[i] = se
        cos_u[i] = ce
    return aw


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


def _geometry_template(q, qd, qh, pm, gr, gb, m):
    """``(d, vr, v_body, a_body)`` per damper from the geometry rows (a model may give its
    own, equal, ``damper_measurements``)."""
    dense_damper_measurements(q, qd, qh, gr, gb, m)


def _true_template(q, qd, qh, u, ud, pm, gr, gb, mx, m):
    """The true measurement vector: ``(d, vr, v_body, a_body)`` per damper, then the
    model's extra measurements, then (for a chain with ``needs_relative_acceleration``)
    each damper's held relative acceleration ``R_j·q̈`` (the law never sees these)."""
    GEOMETRY(q, qd, qh, pm, gr, gb, m)
    if NMX > 0:
        MEASURE(q, qd, qh, u, ud, pm, mx)
        for i in range(NMX):
            m[4 * ND + i] = mx[i]
    if NRA > 0:
        for j in range(ND):
            m[4 * ND + NMX + j] = _dense_dot(gr, j, qh)


def _laws_template(z, m, mm, pl, ps, mem, c):
    """The coefficients every damper's law sets from the measured vector."""
    SMEASURE(m, z, ND * NZD, mem, ps, mm)
    if VECTOR:
        VLAW(mm, pl, c)
        for j in range(ND):
            v = c[j]
            v = v if v > pl[0] else pl[0]
            c[j] = v if v < pl[1] else pl[1]
    else:
        for j in range(ND):
            v = LAW(mm[4 * j], mm[4 * j + 1], mm[4 * j + 2], mm[4 * j + 3], pl)
            if CLIP:
                v = v if v > pl[0] else pl[0]
                v = v if v < pl[1] else pl[1]
            c[j] = v


def _forces_template(z, m, c, pd, force, ceff, dz, rates, hs, m0, c0, zw):
    """Damper forces (and effective coefficients) from the commanded coefficients ``c``;
    with ``rates``, the damper states' derivatives and the dissipated power into ``dz``.

    A damper that advances its own states (``ADVANCE_STATES``): at a stage ``hs`` after
    the step's start, the force is that of the step's starting states (``z``: they are not
    RK4 states, so every stage holds them) advanced by ``hs`` into ``zw`` along the motion
    from the step's start (``m0``, law ``c0``, kept at the first stage) to this stage."""
    for j in range(ND):
        d = m[4 * j]
        vr = m[4 * j + 1]
        iz = j * NZD
        if ADVANCE_STATES and hs > 0.0:
            for i in range(NZD):
                zw[iz + i] = z[iz + i]
            DADVANCE(c0[j], c[j], m0[4 * j], m0[4 * j + 1], d, vr, hs, zw, iz, pd)
            f, ce = DFORCE(c[j], d, vr, zw, iz, pd)
        else:
            f, ce = DFORCE(c[j], d, vr, z, iz, pd)
        force[j] = f
        ceff[j] = ce
        if rates:
            if ADVANCE_STATES:
                if hs == 0.0:  # the first stage: the step's start
                    m0[4 * j] = d
                    m0[4 * j + 1] = vr
                    c0[j] = c[j]
            else:
                DDERIV(c[j], d, vr, z, iz, pd, dz)
            dz[ND * NZD + NZS + j] = f * vr


def _deriv_template(q, qd, z, u, ud, sampled, c_hold, qh, pm, gr, gb, pl, pd, ps, mem, mx, m,
                    mm, c, force, ceff, dqd, dz, hs, m0, c0, zw):
    """The derivatives at one RK4 stage ``hs`` after the step's start, with the inputs
    ``u``, ``ud`` at its time: ``q̈`` into ``dqd``, ``ż`` into ``dz`` (``q̇`` is the rate
    of ``q``)."""
    TRUE(q, qd, qh, u, ud, pm, gr, gb, mx, m)
    if sampled:
        for j in range(ND):
            c[j] = c_hold[j]
    else:
        LAWS(z, m, mm, pl, ps, mem, c)
    FORCES(z, m, c, pd, force, ceff, dz, True, hs, m0, c0, zw)
    ACCEL(q, qd, u, ud, force, pm, dqd)
    if NZS > 0:
        SDERIV(m, z, ND * NZD, mem, ps, dz)


INPUTS = _placeholder
GEOMETRY = _placeholder
TRUE = _placeholder
FORCES = _placeholder


def _batch_template(lo, hi, pm_all, gr_all, gb_all, pl_all, pd_all, ps_all, delays_all, kind,
                    exc, inputs, rows, dt, k_offset, n_steps, k0, ctrl_steps, sampled, states,
                    hist_every, hist, out, work):
    """Integrate scenario rows ``lo:hi`` for ``n_steps`` RK4 steps (global steps from
    ``k_offset``; samples after chunk-local step ``k0`` enter the sums). ``work`` is a
    scratch array of ``N_WORK`` rows (:func:`work_shape`). Returns 0.

    Compiled without numba's reference counting (``_nrt=False``): every array is the
    caller's, so views cost no atomic counts in the step loop."""
    nz = ND * NZD + NZS + ND
    o_e = nz - ND
    nx = 2 * NQ + nz
    half = 0.5 * dt
    inv_half = 1.0 / half
    sixth = dt / 6.0
    n_hist = hist.shape[1]
    nm = 4 * ND + NMX
    nmt = nm + NRA * ND
    # work rows (views of the caller's scratch: this kernel allocates nothing)
    q = work[0, :NQ]
    qd = work[1, :NQ]
    z = work[2, :nz]
    sq = work[3, :NQ]
    sqd = work[4, :NQ]
    sz = work[5, :nz]
    a1 = work[6, :NQ]
    a2 = work[7, :NQ]
    a3 = work[8, :NQ]
    a4 = work[9, :NQ]
    z1 = work[10, :nz]
    z2 = work[11, :nz]
    z3 = work[12, :nz]
    z4 = work[13, :nz]
    v2 = work[14, :NQ]
    v3 = work[15, :NQ]
    vq = work[16, :NQ]  # the stage-1 rate (q̇ itself) lands here unused
    qh = work[17, :NQ]
    c_hold = work[18, :ND]
    c = work[19, :ND]
    force = work[20, :ND]
    u = work[21, :NIN]
    ud = work[22, :NIN]
    mx = work[23, :max(1, NMX)]
    m = work[24, :nmt]
    mm = work[25, :nm]
    # the sensor chain's sampled memory: its size is a value (a delay), not the structure
    nmem = states.shape[1] - (nx + NQ + ND)
    mem = work[26, :nmem]
    sig = work[27, :NOUT]
    energy_k0 = work[28, :ND]
    u0 = work[29, :NIN]
    ud0 = work[30, :NIN]
    um = work[31, :NIN]
    udm = work[32, :NIN]
    ceff = work[33, :ND]
    m0 = work[34, :nm]  # an advancing damper's motion and law at the step's start
    c0 = work[35, :ND]
    zw = work[36, :nz]  # its states advanced to a stage
    sin_u = work[37, :NIN]  # a sine's A·sin, A·cos of ω(t − τ_i) at the step's start
    cos_u = work[38, :NIN]
    c_cmd = work[39, :ND]  # the laws' coefficients over the period a sample ends
    is_sine = kind == EXC_SINE
    for i in range(nz):  # derivatives nobody writes stay 0
        z1[i] = 0.0
        z2[i] = 0.0
        z3[i] = 0.0
        z4[i] = 0.0
    for r in range(lo, hi):
        pm = pm_all[r]
        gr = gr_all[r]
        gb = gb_all[r]
        pl = pl_all[r]
        pd = pd_all[r]
        ps = ps_all[r]
        delays = delays_all[r]
        e = exc[r]
        row = rows[r]
        for i in range(NQ):
            q[i] = states[r, i]
            qd[i] = states[r, NQ + i]
            qh[i] = states[r, nx + i]
        for i in range(nz):
            z[i] = states[r, 2 * NQ + i]
        for j in range(ND):
            c_hold[j] = states[r, nx + NQ + j]
            energy_k0[j] = z[o_e + j]
        for i in range(nmem):
            mem[i] = states[r, nx + NQ + ND + i]
        for i in range(out.shape[1]):
            out[r, i] = 0.0
        fail = 0
        k_done = 0
        cmin = pl[0]
        cmax = pl[1]
        bound, a_bound = K.divergence_bounds(K.input_scale(kind, exc[r:r + 1], inputs,
                                                           rows[r:r + 1], 1))
        omega = 2.0 * math.pi * e[1] if is_sine else 0.0
        rot_c = math.cos(omega * half)
        rot_s = math.sin(omega * half)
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
                    _sine_sync(e, delays, kg, dt, rot_c, rot_s, sin_u, cos_u)
                aw = _sine_inputs(omega, rot_c, rot_s, sin_u, cos_u, u0, ud0, um, udm, u, ud)
            else:
                INPUTS(kind, e, inputs, row, delays, t, tl, inv_half, u0, ud0)
                INPUTS(kind, e, inputs, row, delays, t + half, tl + half, inv_half, um, udm)
                aw = INPUTS(kind, e, inputs, row, delays, t + dt, tl + dt, inv_half, u, ud)
            if hold or (SAMPLES and not sampled):  # perfect sensors sample nothing
                TRUE(q, qd, qh, u0, ud0, pm, gr, gb, mx, m)
                if COMMANDS:  # what the laws commanded from the outputs held until now
                    if sampled:
                        for j in range(ND):
                            c_cmd[j] = c_hold[j]
                    else:
                        LAWS(z, m, mm, pl, ps, mem, c_cmd)
                SSAMPLE(m, z, ND * NZD, mem, ps, kg, c_cmd)
                if hold:
                    LAWS(z, m, mm, pl, ps, mem, c_hold)
            # RK4; the rate of q at a stage is that stage's q̇ (kept as v2, v3 for the sum)
            DERIV(q, qd, z, u0, ud0, sampled, c_hold, qh, pm, gr, gb, pl, pd, ps, mem, mx, m, mm,
                  c, force, ceff, a1, z1, 0.0, m0, c0, zw)
            _stage_state(q, qd, z, qd, a1, z1, half, vq, sq, sqd, sz)
            DERIV(sq, sqd, sz, um, udm, sampled, c_hold, qh, pm, gr, gb, pl, pd, ps, mem, mx, m,
                  mm, c, force, ceff, a2, z2, half, m0, c0, zw)
            _stage_state(q, qd, z, sqd, a2, z2, half, v2, sq, sqd, sz)
            DERIV(sq, sqd, sz, um, udm, sampled, c_hold, qh, pm, gr, gb, pl, pd, ps, mem, mx, m,
                  mm, c, force, ceff, a3, z3, half, m0, c0, zw)
            _stage_state(q, qd, z, sqd, a3, z3, dt, v3, sq, sqd, sz)
            DERIV(sq, sqd, sz, u, ud, sampled, c_hold, qh, pm, gr, gb, pl, pd, ps, mem, mx, m,
                  mm, c, force, ceff, a4, z4, dt, m0, c0, zw)
            for i in range(NQ):
                q[i] = q[i] + sixth * (qd[i] + 2.0 * (v2[i] + v3[i]) + sqd[i])
                qd[i] = qd[i] + sixth * (a1[i] + 2.0 * (a2[i] + a3[i]) + a4[i])
            for i in range(nz):
                z[i] = z[i] + sixth * (z1[i] + 2.0 * (z2[i] + z3[i]) + z4[i])
            # end of step: the law at the new state with the held acceleration of the step's
            # start, the coefficient applied there, the new held acceleration
            TRUE(q, qd, qh, u, ud, pm, gr, gb, mx, m)
            if sampled:
                for j in range(ND):
                    c[j] = c_hold[j]
            else:
                LAWS(z, m, mm, pl, ps, mem, c)
            if ADVANCE_STATES:  # the damper's states along the accepted motion
                for j in range(ND):
                    DADVANCE(c0[j], c[j], m0[4 * j], m0[4 * j + 1], m[4 * j], m[4 * j + 1], dt,
                             z, j * NZD, pd)
            FORCES(z, m, c, pd, force, ceff, z1, False, 0.0, m0, c0, zw)
            ACCEL(q, qd, u, ud, force, pm, qh)
            OUTPUTS(q, qd, qh, u, ud, force, pm, sig)
            # divergence: a NaN fails every comparison
            ok = True
            for i in range(NQ):
                if not (abs(q[i]) < bound and abs(qd[i]) < bound and abs(qh[i]) < a_bound):
                    ok = False
            if not ok:
                fail = kg + 1
                break
            if k + 1 == k0:  # the metric window starts: energy from here
                for j in range(ND):
                    energy_k0[j] = z[o_e + j]
            if k + 1 > k0:
                _accumulate(out, r, sig, m, c, force, u[0], aw, cmin, cmax)
            if hist_every > 0 and (k + 1) % hist_every == 0:
                hr = (k + 1) // hist_every - 1
                if hr < n_hist:
                    hist[r, hr, 0] = t + dt
                    for i in range(NOUT):
                        hist[r, hr, 1 + i] = sig[i]
                    for j in range(ND):
                        hist[r, hr, 1 + NOUT + j] = ceff[j]
        base = C.N_OUT + N_SIG_COLS * NOUT
        total = 0.0
        for j in range(ND):
            ej = z[o_e + j] - energy_k0[j]
            out[r, base + N_DAMP_COLS * j + DAMP_ENERGY] = ej
            total += ej
        out[r, C.OUT_ENERGY] = total
        out[r, C.OUT_N_SAMPLES] = float(max(0, k_done - k0))
        out[r, C.OUT_STATUS] = C.STATUS_OK if fail == 0 else C.STATUS_DIVERGED
        out[r, C.OUT_FAIL_STEP] = float(fail)
        for i in range(NQ):
            states[r, i] = q[i]
            states[r, NQ + i] = qd[i]
            states[r, nx + i] = qh[i]
        for i in range(nz):
            states[r, 2 * NQ + i] = z[i]
        for j in range(ND):
            states[r, nx + NQ + j] = c_hold[j]
        for i in range(nmem):
            states[r, nx + NQ + ND + i] = mem[i]
    return 0


def _accumulate_template(o, r, sig, m, c, force, yw, aw, cmin, cmax):
    """Add one sample to the metric sums of a scenario."""
    if REF_D >= 0:
        o[r, C.OUT_SUM_Y1_SQ] += sig[REF_D] * sig[REF_D]
        o[r, C.OUT_MAX_Y1] = max(o[r, C.OUT_MAX_Y1], abs(sig[REF_D]))
    if REF_V >= 0:
        o[r, C.OUT_SUM_V1_SQ] += sig[REF_V] * sig[REF_V]
        o[r, C.OUT_MAX_V1] = max(o[r, C.OUT_MAX_V1], abs(sig[REF_V]))
    if REF_A >= 0:
        o[r, C.OUT_SUM_A1_SQ] += sig[REF_A] * sig[REF_A]
        o[r, C.OUT_MAX_A1] = max(o[r, C.OUT_MAX_A1], abs(sig[REF_A]))
    o[r, C.OUT_SUM_AW_SQ] += aw * aw
    o[r, C.OUT_SUM_YW_SQ] += yw * yw
    d0 = m[0]
    o[r, C.OUT_SUM_D_SQ] += d0 * d0
    o[r, C.OUT_MAX_D] = max(o[r, C.OUT_MAX_D], abs(d0))
    o[r, C.OUT_SUM_F_SQ] += force[0] * force[0]
    for i in range(NOUT):
        b = C.N_OUT + N_SIG_COLS * i
        o[r, b + SIG_SUM_SQ] += sig[i] * sig[i]
        o[r, b + SIG_MAX] = max(o[r, b + SIG_MAX], abs(sig[i]))
    share = 1.0 / ND
    for j in range(ND):
        b = C.N_OUT + N_SIG_COLS * NOUT + N_DAMP_COLS * j
        d = m[4 * j]
        o[r, b + DAMP_SUM_D_SQ] += d * d
        o[r, b + DAMP_MAX_D] = max(o[r, b + DAMP_MAX_D], abs(d))
        o[r, b + DAMP_SUM_F_SQ] += force[j] * force[j]
        at_min = 1.0 if c[j] == cmin else 0.0
        at_max = 1.0 if c[j] == cmax else 0.0
        o[r, b + DAMP_N_CMIN] += at_min
        o[r, b + DAMP_N_CMAX] += at_max
        o[r, C.OUT_N_CMIN] += at_min * share
        o[r, C.OUT_N_CMAX] += at_max * share


_accumulate = _placeholder


# -- building -----------------------------------------------------------------------------------
_KERNELS: dict[tuple, object] = {}
_LOCK = threading.Lock()


def _safe(name: str) -> str:
    return re.sub(r"[^0-9A-Za-z]+", "_", name).strip("_")


#: Rows of the scratch array of :func:`_batch_template`.
N_WORK = 40


def work_shape(sizes: dict[str, int]) -> tuple[int, int]:
    """Shape of the scratch array one call of a generic kernel needs."""
    width = max(sizes["nq"], sizes["nx"], sizes["nd"], sizes["nin"], sizes["nmt"],
                sizes["nmem"], sizes["nout"], 1)
    return N_WORK, width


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
            "n_out": C.N_OUT + N_SIG_COLS * nout + N_DAMP_COLS * nd, "n_hist": 1 + nout + nd}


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
    from ..control.dispatch import law_of_row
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
        inputs = make(_inputs_template, "inputs")
        geometry = getattr(model, "damper_measurements", None) or make(_geometry_template,
                                                                       "geometry")
        true = make(_true_template, "true", INPUTS=inputs, GEOMETRY=geometry)
        laws = make(_laws_template, "laws", TRUE=true)
        forces = make(_forces_template, "forces", LAWS=laws)
        deriv = make(_deriv_template, "deriv", FORCES=forces)
        acc = make(_accumulate_template, "acc", DERIV=deriv)
        kernel = make(_batch_template, "batch", inline=False, _accumulate=acc)
        _KERNELS[key] = kernel
        return kernel
