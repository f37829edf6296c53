"""Write your own control law in Python and run it at compiled speed.

A law is a numba-compiled function of the measured signals and a parameter vector::

    c = law(d, vr, v_body, a_body, p)

``d = y1 − y2`` [m], ``vr = ẏ1 − ẏ2`` [m/s], ``v_body = ẏ1`` [m/s], ``a_body = ÿ1`` [m/s²];
``p = [cmin, cmax, *your parameters]``. The engine clips ``c`` to [cmin, cmax].

This example is a "soft" skyhook: the skyhook demand is faded out below a carbody speed
``v0`` with a smooth gain ``v² / (v² + v0²)``, so the damper does not chatter around
ẏ1 = 0. Run it with ``python examples/user_law.py``.
"""

import numba
import numpy as np

import raildamp as rd


@numba.njit(cache=True)
def soft_skyhook(d, vr, v_body, a_body, p):
    csky, v0 = p[2], p[3]
    if vr == 0.0 or v_body * vr < 0.0:
        return p[0]
    fade = v_body * v_body / (v_body * v_body + v0 * v0)
    return fade * csky * v_body / vr


SOFT_SKYHOOK = rd.UserLaw("soft-sh", soft_skyhook, parameters=(5.0e4, 0.005),
                          label="soft skyhook")


def main() -> None:
    freqs = rd.frequency_grid(0.5, 20.0, 40)
    result = rd.simulate(["passive", "sh"], rd.SteppedSine(freqs), duration=30.0)
    mine = rd.simulate([SOFT_SKYHOOK], rd.SteppedSine(freqs), duration=30.0)
    for name, h in [("passive", result.transmissibility[0]), ("sh", result.transmissibility[1]),
                    ("soft-sh", mine.transmissibility[0])]:
        print(f"{name:8s} mean H = {np.mean(h):.4f}   H(1.5 Hz) = {np.interp(1.5, freqs, h):.3f}")


if __name__ == "__main__":
    main()
