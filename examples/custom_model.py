"""A vehicle model the engine has never seen: carbody, bogie and wheelset in lateral motion.

The paper's quarter model puts the bogie straight on the rail through the primary spring.
This one adds the wheelset between them, with primary lateral damping and a linear
wheel–rail lateral coupling (a contact stiffness and the creep damping of a wheelset
rolling at speed ``V``, ``c_w ≈ 2·f22/V`` for a lateral creep coefficient ``f22``)::

    mc·ÿ1 = −ks·(y1 − y2) − F
    mb·ÿ2 =  ks·(y1 − y2) + F − kp·(y2 − y3) − cp·(ẏ2 − ẏ3)
    mw·ÿ3 =  kp·(y2 − y3) + cp·(ẏ2 − ẏ3) − kw·(y3 − yw) − cw·(ẏ3 − ẏw)

with ``F`` the semi-active secondary damper's force (the law runs on it, from the
carbody above). Carbody, bogie, secondary and primary stiffness come from the parameter
set (the paper's Table 1 by default); the wheelset's values are stated assumptions.

Run it::

    python examples/custom_model.py                              # a short sweep
    raildamp sweep --model-file examples/custom_model.py --model carbody-bogie-wheelset \\
        --law sh --law new-sh --fmin 0.5 --fmax 20 --count 40
"""

from __future__ import annotations

import numba
import numpy as np

import raildamp as rd
from raildamp.models import DamperSite, LinearModel, Signal, TrackInput, VehicleModel

#: Wheelset mass [kg] (a solid-axle passenger wheelset is 1.3–1.8 t: an assumption).
WHEELSET_MASS_KG = 1500.0
#: Primary lateral damping [N·s/m] (an assumption: a rubber-bushed primary, ~5 % of critical).
PRIMARY_DAMPING_N_S_M = 1.5e4
#: Wheel–rail lateral contact stiffness [N/m] (an assumption).
CONTACT_STIFFNESS_N_M = 4.0e7
#: Creep damping ``2·f22/V`` [N·s/m] at f22 = 6.4 MN, V = 40 m/s (an assumption).
CREEP_DAMPING_N_S_M = 3.2e5


@numba.njit(cache=True)
def accelerations(q, qd, u, ud, force, p, qdd):
    """``p = (mc, mb, mw, ks, kp, cp, kw, cw)``; ``q = (y1, y2, y3)``."""
    secondary = p[3] * (q[0] - q[1]) + force[0]
    primary = p[4] * (q[1] - q[2]) + p[5] * (qd[1] - qd[2])
    contact = p[6] * (q[2] - u[0]) + p[7] * (qd[2] - ud[0])
    qdd[0] = -secondary / p[0]
    qdd[1] = (secondary - primary) / p[1]
    qdd[2] = (primary - contact) / p[2]


@numba.njit(cache=True)
def outputs(q, qd, qdd, u, ud, force, p, out):
    """Carbody displacement, velocity, acceleration; bogie and wheelset displacement."""
    out[0] = q[0]
    out[1] = qd[0]
    out[2] = qdd[0]
    out[3] = q[1]
    out[4] = q[2]


class CarbodyBogieWheelset(VehicleModel):
    """Lateral carbody–bogie–wheelset model with primary damping (3 DOF)."""

    name = "carbody-bogie-wheelset"
    description = ("3-DOF lateral carbody–bogie–wheelset with primary damping and a linear "
                   "wheel–rail coupling (examples/custom_model.py)")
    coordinates = (Signal("y1", "m", "carbody lateral"), Signal("y2", "m", "bogie lateral"),
                   Signal("y3", "m", "wheelset lateral"))
    inputs = (TrackInput("yw", 0.0, "track alignment under the wheelset"),)
    dampers = (DamperSite("secondary", "secondary lateral damper, carbody–bogie"),)
    output_signals = (Signal("y1_m", "m", "carbody lateral displacement"),
                      Signal("v1_m_s", "m/s", "carbody lateral velocity"),
                      Signal("a1_m_s2", "m/s²", "carbody lateral acceleration"),
                      Signal("y2_m", "m", "bogie lateral displacement"),
                      Signal("y3_m", "m", "wheelset lateral displacement"))
    reference_outputs = ("y1_m", "v1_m_s", "a1_m_s2")

    # plain functions as class attributes would become methods: keep them static
    accelerations = staticmethod(accelerations)
    outputs = staticmethod(outputs)

    def pack(self, params) -> np.ndarray:
        v = params.vehicle
        return np.array([v.carbody_mass, v.bogie_mass, WHEELSET_MASS_KG,
                         v.secondary_stiffness, v.primary_stiffness, PRIMARY_DAMPING_N_S_M,
                         CONTACT_STIFFNESS_N_M, CREEP_DAMPING_N_S_M])

    def damper_geometry(self, params):
        # the damper acts across (y1, y2); the law reads the carbody above it
        return np.array([[1.0, -1.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])

    def linear_parts(self, params) -> LinearModel:
        v = params.vehicle
        ks, kp, cp = v.secondary_stiffness, v.primary_stiffness, PRIMARY_DAMPING_N_S_M
        kw, cw = CONTACT_STIFFNESS_N_M, CREEP_DAMPING_N_S_M
        mass = np.diag([v.carbody_mass, v.bogie_mass, WHEELSET_MASS_KG])
        stiffness = np.array([[ks, -ks, 0.0], [-ks, ks + kp, -kp], [0.0, -kp, kp + kw]])
        damping = np.array([[0.0, 0.0, 0.0], [0.0, cp, -cp], [0.0, -cp, cp + cw]])
        return LinearModel(mass, damping, stiffness, np.array([[0.0], [0.0], [kw]]),
                           np.array([[0.0], [0.0], [cw]]), ("y1", "y2", "y3"))


MODEL = CarbodyBogieWheelset()


if __name__ == "__main__":
    freqs = rd.frequency_grid(0.5, 20.0, 12)
    params = rd.ParameterSet()
    for mode in MODEL.linearise(params, params.damper.cmin).modes():
        print(f"mode {mode.dominant}: {mode.frequency_hz:.3f} Hz, ζ = {mode.damping_ratio:.3f}")
    result = rd.simulate(["passive", "sh", "new-sh"], rd.SteppedSine(freqs), model=MODEL,
                         duration=20.0)
    for i, law in enumerate(result.laws):
        print(law, np.round(result.transmissibility[i], 3))
