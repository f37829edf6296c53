"""The linear views of ``raildamp explore``: the root locus and the modes of the state's
model at constant damper coefficients (:func:`linear_modes`), and its stability against speed
(:func:`stability_curve`, cached on the model and the parameters it depends on).
"""

from __future__ import annotations

import functools

import numpy as np

from .state import MAX_SPEED_KMH, ExploreState

__all__ = ["linear_modes", "stability_curve", "STABILITY_SPEEDS_KMH"]

#: Coefficients of the root locus between cmin and cmax.
_LOCUS_POINTS = 41


def linear_modes(state: ExploreState) -> dict:
    """The linear modes of the state's model with its dampers at a constant coefficient:
    the root locus from ``cmin`` to ``cmax`` and the modes at passive, ``cmin`` and ``cmax``.

    Parameters
    ----------
    state : ExploreState
        The setting (its parameter set).

    Returns
    -------
    dict
        ``{"locus": {"c": [...], "real": [[...] per mode], "imag": [...]},
        "marks": [{"label", "c", "modes": [{"frequency_hz", "damping_ratio", "dominant",
        "real", "imag"}]}], "speed_kmh"}`` (real and imaginary parts of the eigenvalues
        [1/s]; ``speed_kmh``: the speed of the linearisation, None on a model that does not
        depend on the speed).
    """
    from ..models import get_model

    params = state.parameters()
    model = get_model(state.model).for_parameters(params)
    d = params.damper
    speed = state.speed_kmh / 3.6 if state.speed_dependent else None

    def modes_at(c: float) -> list[dict]:
        out = []
        for m in model.linearise(params, float(c), speed_m_s=speed).modes():
            omega_n = 2 * np.pi * m.undamped_frequency_hz
            out.append({"frequency_hz": float(m.frequency_hz),
                        "damping_ratio": float(m.damping_ratio), "dominant": m.dominant,
                        "real": float(-m.damping_ratio * omega_n),
                        "imag": float(2 * np.pi * m.frequency_hz)})
        return out

    cs = np.linspace(d.cmin, d.cmax, _LOCUS_POINTS)
    rows = [modes_at(c) for c in cs]
    n = min(len(r) for r in rows)
    locus = {"c": cs.tolist(), "real": [[r[i]["real"] for r in rows] for i in range(n)],
             "imag": [[r[i]["imag"] for r in rows] for i in range(n)]}
    marks = [{"label": label, "c": float(c), "modes": modes_at(c)}
             for label, c in (("passive", model.passive_damping(params)), ("cmin", d.cmin),
                              ("cmax", d.cmax))]
    return {"locus": locus, "marks": marks, "speed_kmh": state.speed_kmh if speed else None}


#: The speeds of the stability view [km/h].
STABILITY_SPEEDS_KMH = tuple(float(v) for v in np.arange(10.0, MAX_SPEED_KMH + 1.0, 5.0))


def stability_curve(state: ExploreState) -> dict:
    """Damping ratio of the least damped mode against speed, with every damper at ``cmin``,
    at the passive coefficient and at ``cmax``, and the linear critical speed of each:
    :func:`~raildamp.studies.stability.stability_sweep`, as ``raildamp stability`` runs it.

    Parameters
    ----------
    state : ExploreState
        The setting (a model that depends on the speed; its parameter set).

    Returns
    -------
    dict
        ``{"speed_kmh": [...], "settings": [{"damping", "coefficient_n_s_m",
        "least_damping_ratio": [...], "least_mode": [...], "critical_speed_kmh" (None if
        none in the range), "critical_mode", "critical_frequency_hz"}]}``.
    """
    from ..parameters import LawParameters

    # the modes do not depend on the laws' parameters: a slider of a law reuses the curve
    return _stability_of(state.model, state.parameters().replace(control=LawParameters()))


@functools.lru_cache(maxsize=16)
def _stability_of(model_name: str, params) -> dict:
    """:func:`stability_curve` of a model and a parameter set (cached on both)."""
    from ..models import get_model
    from ..studies.stability import DAMPING_SETTINGS, stability_sweep

    model = get_model(model_name)
    settings = []
    for damping in DAMPING_SETTINGS:
        r = stability_sweep(model, params, STABILITY_SPEEDS_KMH, damping=damping)
        settings.append({"damping": damping, "coefficient_n_s_m": r.coefficient_n_s_m,
                         "least_damping_ratio": r.least_damping_ratio.tolist(),
                         "least_mode": list(r.least_mode),
                         "critical_speed_kmh": r.critical_speed_kmh,
                         "critical_mode": r.critical_mode,
                         "critical_frequency_hz": r.critical_frequency_hz})
    return {"speed_kmh": list(STABILITY_SPEEDS_KMH), "settings": settings}
