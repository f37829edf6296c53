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
set (the paper's Table 1 by default); the model declares its own four parameters (the
wheelset's, with stated assumptions as defaults), which a TOML file's ``[vehicle]`` sets
(``examples/custom_model.toml``). Its linear form is derived from ``accelerations``.

Run it::

    python examples/custom_model.py                              # a short sweep
    raildamp models --model-file examples/custom_model.py --params carbody-bogie-wheelset
    raildamp info --model-file examples/custom_model.py --params examples/custom_model.toml
    raildamp sweep --model-file examples/custom_model.py --model carbody-bogie-wheelset \\
        --law sh --law new-sh --fmin 0.5 --fmax 20 --count 40
"""

from __future__ import annotations

import numba
import numpy as np

import raildamp as rd
from raildamp.declarations import Parameter
from raildamp.models import DamperSite, Signal, TrackInput, VehicleModel

_ASSUMED = "an assumption of this example (examples/custom_model.py)"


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
    # its own numbers, declared once: set them in [vehicle] of a --params TOML file
    # (examples/custom_model.toml) or with MODEL.with_parameters(params, wheelset_mass=...)
    parameters = (
        Parameter("wheelset_mass", "kg", 1500.0, "wheelset mass",
                  low=100.0, high=1.0e4, reason="a solid-axle wheelset is 1.3–1.8 t",
                  source=_ASSUMED),
        Parameter("primary_damping", "N·s/m", 1.5e4, "primary lateral damping cp",
                  low=0.0, high=1.0e7, reason="a rubber-bushed primary is ~5 % of critical",
                  source=_ASSUMED),
        Parameter("contact_stiffness", "N/m", 4.0e7, "wheel–rail lateral contact stiffness kw",
                  low=1.0e5, high=1.0e10, low_open=True,
                  reason="a contact of at least 0.1 MN/m and at most a rigid rail",
                  source=_ASSUMED),
        Parameter("creep_damping", "N·s/m", 3.2e5, "creep damping cw = 2·f22/V",
                  low=0.0, high=1.0e9, reason="2·f22/V at f22 = 6.4 MN, V = 40 m/s is 3.2e5",
                  source=_ASSUMED),
    )
    # the fields of [vehicle] (the paper's Table 1 by default) it reads as well
    vehicle_fields = ("carbody_mass", "bogie_mass", "secondary_stiffness",
                      "primary_stiffness")

    # plain functions as class attributes would become methods: keep them static
    accelerations = staticmethod(accelerations)
    outputs = staticmethod(outputs)

    def pack(self, params) -> np.ndarray:
        v, own = params.vehicle, self.parameter_values(params)
        return np.array([v.carbody_mass, v.bogie_mass, own["wheelset_mass"],
                         v.secondary_stiffness, v.primary_stiffness, own["primary_damping"],
                         own["contact_stiffness"], own["creep_damping"]])

    def damper_geometry(self, params):
        # the damper acts across (y1, y2); the law reads the carbody above it
        return np.array([[1.0, -1.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])

    # no linear_parts: raildamp derives the linear form (info, stability, the analytic
    # responses) from accelerations()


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
