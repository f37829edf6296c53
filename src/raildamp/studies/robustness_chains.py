"""The chains of the robustness study: the damper axis (:data:`DAMPERS`: ideal, lags,
Bouc–Wen with each inverse model), the sensor axis (:data:`SENSORS`: perfect, typical with
each estimator) and the sensor-quality axis (:data:`NOISE_SCALES`); a :class:`Chain` pairs a
damper with a sensor chain and puts both into a parameter set, and :func:`standard_chains`
lists every pairing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

from ..parameters import ParameterSet

__all__ = ["DamperChoice", "SensorChoice", "Chain", "DAMPERS", "SENSORS", "NOISE_SCALES",
           "REALISTIC_PREFERENCE", "standard_chains"]


@dataclass(frozen=True)
class DamperChoice:
    """One point of the damper axis.

    Attributes
    ----------
    name : str
        ``ideal``, ``lag-10ms``, ``bouc-wen-continuous``, ...
    label : str
        For tables and legends.
    model : str
        Damper model name (:func:`raildamp.dampers.get_damper`).
    options : tuple of (str, value)
        Its options.
    tau_s : float or None
        The lag's time constant [s]; 0 for the ideal damper (the τ → 0 limit), None for a
        damper without one.
    inverse : str or None
        The inverse model of a voltage-driven damper.
    description : str
    """

    name: str
    label: str
    model: str
    options: tuple[tuple[str, Any], ...] = ()
    tau_s: float | None = None
    inverse: str | None = None
    description: str = ""

    def spec(self):
        """The damper model spec of this chain's damper."""
        from ..parameters.sets import DamperModelSpec

        return DamperModelSpec(self.model, dict(self.options))


@dataclass(frozen=True)
class SensorChoice:
    """One point of the sensor axis.

    Attributes
    ----------
    name : str
        ``perfect``, ``typical-integrate``, ``typical-kalman-x3``, ...
    label : str
    estimator : str or None
        ``integrate`` or ``kalman`` for the ``typical`` chain; None for perfect sensors.
    noise_scale : float or None
        Noise of the ``typical`` sensors, in multiples of their typical noise.
    description : str
    """

    name: str
    label: str
    estimator: str | None = None
    noise_scale: float | None = None
    description: str = ""

    @property
    def perfect(self) -> bool:
        """True for the paper's perfect sensors (no estimator)."""
        return self.estimator is None

    def spec(self, seed: int):
        """The :class:`~raildamp.parameters.sets.SensorSpec` of this point, noise seeded with
        ``seed``.

        Raises whatever the spec raises when this build has no such chain or option (the
        study turns it into a pending chain)."""
        from ..parameters.sets import SensorSpec

        if self.perfect:
            return SensorSpec()
        return SensorSpec("typical", {"estimator": self.estimator, "seed": int(seed),
                                      "noise_scale": self.noise_scale})


def _lag(tau_ms: int) -> DamperChoice:
    return DamperChoice(f"lag-{tau_ms}ms", f"lag τ = {tau_ms} ms", "lag",
                        (("tau_s", tau_ms / 1000.0),), tau_s=tau_ms / 1000.0,
                        description=f"the coefficient follows the law through a first-order lag "
                                    f"of τ = {tau_ms} ms, dc/dt = (c_cmd − c)/τ")


def _bouc_wen(inverse: str) -> DamperChoice:
    how = {"clipped": "on/off clipped-optimal voltage (Dyke et al. 1996)",
           "continuous": "the voltage that inverts the damper's force–voltage map"}[inverse]
    return DamperChoice(f"bouc-wen-{inverse}", f"Bouc–Wen, {inverse} inverse", "bouc-wen",
                        (("inverse", inverse),), inverse=inverse,
                        description=f"modified Bouc–Wen MR damper (Spencer et al. 1997), "
                                    f"hysteresis and a 190 s⁻¹ command filter, driven by {how}")


#: The damper axis, in order.
DAMPERS: tuple[DamperChoice, ...] = (
    DamperChoice("ideal", "ideal", "ideal", tau_s=0.0,
                 description="the law's coefficient at once and exactly (the paper's MR damper)"),
    _lag(5), _lag(10), _lag(20), _lag(30),
    _bouc_wen("clipped"), _bouc_wen("continuous"),
)


def _typical(estimator: str, scale: float = 1.0) -> SensorChoice:
    how = {"integrate": "velocities by integrating the accelerometers (high-passed)",
           "kalman": ("velocities and displacements from a Kalman filter on the quarter model "
                      "that knows the commanded force")
           }[estimator]
    suffix = "" if scale == 1.0 else f"-x{scale:g}"
    noise = "typical noise" if scale == 1.0 else (
        "no noise" if scale == 0.0 else f"{scale:g} × typical noise")
    return SensorChoice(f"typical-{estimator}{suffix}", f"typical, {estimator}"
                        + ("" if scale == 1.0 else f", noise ×{scale:g}"),
                        estimator=estimator, noise_scale=float(scale),
                        description=f"typical accelerometers and stroke sensor ({noise}, "
                                    f"bandwidth, sampling), {how}")


#: The sensor axis, in order.
SENSORS: tuple[SensorChoice, ...] = (
    SensorChoice("perfect", "perfect", description="the true signals (the paper's assumption)"),
    _typical("integrate"), _typical("kalman"),
)

#: The sensor-quality axis: noise of the ``typical`` sensors [× typical], run with the
#: ideal damper (1 is the sensor axis's own point).
NOISE_SCALES = (0.0, 1.0, 3.0, 10.0)

#: What "realistic" means, in order of preference: the first chain of this list that the
#: study ran (the report says which, and why the ones before it are missing).
REALISTIC_PREFERENCE = ("bouc-wen-continuous/typical-kalman", "lag-20ms/typical-kalman",
                        "lag-20ms/perfect")


@dataclass(frozen=True)
class Chain:
    """A damper model and a sensor chain: one row of the study."""

    damper: DamperChoice
    sensors: SensorChoice

    @property
    def name(self) -> str:
        """The chain's name, ``DAMPER/SENSORS``."""
        return f"{self.damper.name}/{self.sensors.name}"

    @property
    def label(self) -> str:
        """The chain's label for the report."""
        return f"{self.damper.label} / {self.sensors.label} sensors"

    def params(self, base: ParameterSet, seed: int) -> ParameterSet:
        """``base`` with this chain's damper model and sensor chain (noise seeded with
        ``seed``): both travel in the parameter set to every run."""
        return base.replace(damper_model=self.damper.spec(), sensors=self.sensors.spec(seed))


def _by_name(items, names, what: str):
    table = {i.name: i for i in items}
    out = []
    for n in names:
        if n not in table:
            from ..errors import did_you_mean

            raise did_you_mean(n, list(table), what=what)
        if table[n] not in out:
            out.append(table[n])
    return out


def standard_chains(dampers: Sequence[str] | None = None, sensors: Sequence[str] | None = None,
                    *, noise_scales: Sequence[float] = NOISE_SCALES) -> tuple[Chain, ...]:
    """Every chosen damper with every chosen sensor chain, then the sensor-quality axis.

    Parameters
    ----------
    dampers, sensors : sequence of str, optional
        Names from :data:`DAMPERS` and :data:`SENSORS` (default: all).
    noise_scales : sequence of float
        Noise levels of the ``typical`` sensors run with the ideal damper (for every chosen
        ``typical`` estimator, if ``ideal`` is chosen).

    Raises
    ------
    UnknownNameError
        For a name not on the axis.
    """
    ds = list(DAMPERS) if dampers is None else _by_name(DAMPERS, dampers, "damper chain")
    ss = list(SENSORS) if sensors is None else _by_name(SENSORS, sensors, "sensor chain")
    chains = [Chain(d, s) for d in ds for s in ss]
    if DAMPERS[0] in ds:
        for s in ss:
            if s.perfect:
                continue
            for scale in noise_scales:
                extra = Chain(DAMPERS[0], _typical(s.estimator, float(scale)))
                if extra not in chains:
                    chains.append(extra)
    return tuple(chains)
