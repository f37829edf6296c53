"""The robustness study's results: a :class:`ChainResult` per chain (its sweep, ride and
claims, or why it is pending or failed) and the whole :class:`Robustness`, with the band
average and the advantage over passive they are read by, the ``results.csv`` rows and
columns (:data:`RESULT_COLUMNS`, :data:`COLUMN_DESCRIPTIONS`) and the ``claims.json``
records.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..parameters import ParameterSet
from .claims import CLAIMS, ClaimResult
from .robustness_chains import REALISTIC_PREFERENCE, Chain
from .robustness_settings import RobustnessSettings

__all__ = ["REDUCTION_CLAIM_IDS", "STATUSES", "ChainResult", "Robustness", "RESULT_COLUMNS",
           "COLUMN_DESCRIPTIONS", "band_mean", "advantage_pct"]

#: The paper's 14.6 Hz reductions of a new law against its conventional one (SH: 3a, 3b;
#: DV: 5c, 5d; mixed: 6b, 6c, 6d), the claims each chain is asked about.
REDUCTION_CLAIM_IDS = ("3a", "3b", "5c", "5d", "6b", "6c", "6d")
_REDUCTION_CLAIMS = tuple(c for c in CLAIMS if c.id in REDUCTION_CLAIM_IDS)


# -- results ---------------------------------------------------------------------------------
#: Chain status: ran, could not run in this build, or stopped by the engine.
STATUSES = ("ok", "pending", "failed")


def band_mean(frequency_hz: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Average over the grid's band, ``∫v df / (f_max − f_min)`` by the trapezoidal rule
    (the grid need not be uniform), along the last axis."""
    f = np.asarray(frequency_hz, dtype=float)
    return np.trapezoid(np.asarray(values, dtype=float), f, axis=-1) / (f[-1] - f[0])


def advantage_pct(value, passive):
    """``100·(1 − value/passive)``: how much lower than passive, in % of passive."""
    return 100.0 * (1.0 - np.asarray(value, dtype=float) / np.asarray(passive, dtype=float))


@dataclass(frozen=True)
class ChainResult:
    """One chain's runs and what they say.

    Attributes
    ----------
    chain : Chain
    status : {"ok", "pending", "failed"}
    reason : str
        Why a chain is pending or failed ("" when ok).
    sweep : SweepResult or None
        The stepped-sine runs (rows = laws).
    ride : RideResult or None
        The track run (one speed).
    claims : tuple of ClaimResult
        The 14.6 Hz reductions (:data:`REDUCTION_CLAIM_IDS`), in that order.
    wall_time_s : float
    """

    chain: Chain
    status: str
    reason: str = ""
    sweep: Any = field(default=None, repr=False)
    ride: Any = field(default=None, repr=False)
    claims: tuple[ClaimResult, ...] = ()
    wall_time_s: float = 0.0

    @property
    def ok(self) -> bool:
        """True when the chain ran."""
        return self.status == "ok"

    @property
    def name(self) -> str:
        """The chain's name, ``DAMPER/SENSORS``."""
        return self.chain.name

    def claim(self, cid: str) -> ClaimResult | None:
        """The result of claim ``cid`` in this chain, or None."""
        for c in self.claims:
            if c.id == cid:
                return c
        return None

    def laws(self) -> tuple[str, ...]:
        """The laws the chain ran (none if it did not run)."""
        return tuple(self.sweep.result.laws) if self.ok else ()

    def mean_transmissibility(self) -> dict[str, float]:
        """Law -> H averaged over the band of the grid (:func:`band_mean`)."""
        if not self.ok:
            return {}
        r = self.sweep.result
        means = band_mean(r.frequency_hz, r.transmissibility)
        return {law: float(means[i]) for i, law in enumerate(r.laws)}

    def ride_metric(self, name: str) -> dict[str, float]:
        """Law -> a ride metric at the study's one speed (``wd_rms_m_s2``, ...)."""
        if not self.ok:
            return {}
        m = self.ride.metric(name)
        return {law: float(m[i, 0]) for i, law in enumerate(self.ride.laws)}

    def advantage(self, metric: str) -> dict[str, float]:
        """Law -> advantage over passive [%] in ``metric``: ``"mean_transmissibility"`` or
        a ride metric (``"wd_rms_m_s2"``, ``"en12299_lateral"``)."""
        values = (self.mean_transmissibility() if metric == "mean_transmissibility"
                  else self.ride_metric(metric))
        if not values:
            return {}
        return {law: float(advantage_pct(v, values["passive"])) for law, v in values.items()}


#: Columns of ``results.csv``, in order (docs/outputs.md describes them).
RESULT_COLUMNS = ("chain", "damper", "tau_s", "inverse", "sensors", "estimator", "noise_scale",
                  "status", "law", "case", "frequency_hz", "speed_kmh", "rms_displacement_m",
                  "rms_velocity_m_s", "rms_acceleration_m_s2", "transmissibility",
                  "wd_rms_m_s2", "en12299_lateral", "advantage_pct")

#: What each column of ``results.csv`` holds.
COLUMN_DESCRIPTIONS = {
    "chain": "chain name, damper/sensors (e.g. lag-20ms/typical-kalman)",
    "damper": "damper model: ideal, lag, bouc-wen",
    "tau_s": "lag time constant [s]; 0 for the ideal damper; empty for bouc-wen",
    "inverse": "inverse model of bouc-wen (clipped, continuous); empty otherwise",
    "sensors": "sensor chain: perfect or typical",
    "estimator": "estimator of the typical sensors (integrate, kalman); empty for perfect",
    "noise_scale": "noise of the typical sensors [x typical]; empty for perfect",
    "status": "ok; pending (this build cannot run the chain, metrics empty); failed (the "
              "engine stopped it, metrics empty)",
    "law": "control law",
    "case": "sine (one grid frequency of the stepped sine), grid-mean (the band average "
            "over the grid), track (the random track at speed_kmh)",
    "frequency_hz": "stepped-sine frequency [Hz] (sine rows)",
    "speed_kmh": "vehicle speed [km/h] (track rows)",
    "rms_displacement_m": "r.m.s. carbody lateral displacement [m] (sine, track)",
    "rms_velocity_m_s": "r.m.s. carbody lateral velocity [m/s] (sine)",
    "rms_acceleration_m_s2": "r.m.s. carbody lateral acceleration [m/s^2] (sine; track: "
                             "unweighted, after the settling time)",
    "transmissibility": "H = RMS(y1'')/RMS(yw'') (sine); its band average over the grid, "
                        "trapezoidal rule (grid-mean)",
    "wd_rms_m_s2": "r.m.s. of the W_d-weighted carbody lateral acceleration [m/s^2] (track)",
    "en12299_lateral": "partial EN 12299 N_MV, lateral term only, 6*a_YP95^Wd [-] (track)",
    "advantage_pct": "100*(1 - law/passive) in the same chain and case: of transmissibility "
                     "(sine, grid-mean), of wd_rms_m_s2 (track); positive = better than "
                     "passive",
}


@dataclass(frozen=True)
class Robustness:
    """The whole study.

    Attributes
    ----------
    settings : RobustnessSettings
    params : ParameterSet
        Resolved parameters of the ideal damper (fc, fcn set), shared by every chain.
    chains : tuple of ChainResult
        In the order of ``settings.chains``.
    timings : dict
        Wall time of each stage [s].
    provenance : dict
    """

    settings: RobustnessSettings
    params: ParameterSet
    chains: tuple[ChainResult, ...]
    timings: dict[str, float]
    provenance: dict[str, Any] = field(repr=False)

    def chain(self, name: str) -> ChainResult:
        """The result of the chain called ``name`` (did-you-mean when unknown)."""
        for c in self.chains:
            if c.name == name:
                return c
        from ..errors import did_you_mean

        raise did_you_mean(name, [c.name for c in self.chains], what="chain")

    def has(self, name: str) -> bool:
        """True when the chain called ``name`` ran."""
        return any(c.name == name and c.ok for c in self.chains)

    @property
    def baseline(self) -> ChainResult | None:
        """The paper's chain (ideal damper, perfect sensors), if it ran."""
        return next((c for c in self.chains if c.name == "ideal/perfect" and c.ok), None)

    def realistic(self) -> tuple[ChainResult | None, list[str]]:
        """The first chain of :data:`REALISTIC_PREFERENCE` that ran, and why each one
        before it is missing (one sentence each)."""
        skipped = []
        for name in REALISTIC_PREFERENCE:
            found = next((c for c in self.chains if c.name == name), None)
            if found is not None and found.ok:
                return found, skipped
            skipped.append(f"{name}: " + ("not in this run" if found is None
                                          else f"{found.status} ({found.reason})"))
        return None, skipped

    def best_law(self, chain: ChainResult, metric: str = "wd_rms_m_s2") -> list[tuple[str, float]]:
        """``(law, value)`` pairs of ``chain`` from the lowest ``metric`` up (a ride metric or
        ``mean_transmissibility``)."""
        values = (chain.mean_transmissibility() if metric == "mean_transmissibility"
                  else chain.ride_metric(metric))
        return sorted(values.items(), key=lambda kv: (kv[1], kv[0]))

    # -- tables ------------------------------------------------------------------------------
    def rows(self) -> list[dict[str, Any]]:
        """One dict per chain × law × case, keys :data:`RESULT_COLUMNS` (None: empty)."""
        s = self.settings
        out = []
        for cr in self.chains:
            ch = cr.chain
            head = {"chain": ch.name, "damper": ch.damper.model, "tau_s": ch.damper.tau_s,
                    "inverse": ch.damper.inverse, "sensors": "perfect" if ch.sensors.perfect
                    else "typical", "estimator": ch.sensors.estimator,
                    "noise_scale": ch.sensors.noise_scale, "status": cr.status}
            blank = {c: None for c in RESULT_COLUMNS if c not in head}
            if not cr.ok:
                for law in s.laws:
                    for f in s.frequency_hz:
                        out.append({**head, **blank, "law": law, "case": "sine",
                                    "frequency_hz": f})
                    out.append({**head, **blank, "law": law, "case": "grid-mean"})
                    out.append({**head, **blank, "law": law, "case": "track",
                                "speed_kmh": s.speed_kmh})
                continue
            r = cr.sweep.result
            h = np.asarray(r.transmissibility)
            ip = r.index("passive")
            mean_h = cr.mean_transmissibility()
            wd = cr.ride_metric("wd_rms_m_s2")
            for i, law in enumerate(r.laws):
                for j, f in enumerate(r.frequency_hz):
                    out.append({**head, **blank, "law": law, "case": "sine",
                                "frequency_hz": float(f),
                                "rms_displacement_m": float(r.rms_displacement_m[i, j]),
                                "rms_velocity_m_s": float(r.rms_velocity_m_s[i, j]),
                                "rms_acceleration_m_s2": float(r.rms_acceleration_m_s2[i, j]),
                                "transmissibility": float(h[i, j]),
                                "advantage_pct": float(advantage_pct(h[i, j], h[ip, j]))})
                out.append({**head, **blank, "law": law, "case": "grid-mean",
                            "transmissibility": mean_h[law],
                            "advantage_pct": float(advantage_pct(mean_h[law],
                                                                 mean_h["passive"]))})
                k = cr.ride.index(law)
                out.append({**head, **blank, "law": law, "case": "track",
                            "speed_kmh": float(cr.ride.speed_kmh[0]),
                            "rms_displacement_m": float(
                                cr.ride.metric("rms_displacement_m")[k, 0]),
                            "rms_acceleration_m_s2": float(
                                cr.ride.metric("rms_acceleration_m_s2")[k, 0]),
                            "wd_rms_m_s2": wd[law],
                            "en12299_lateral": float(cr.ride.metric("en12299_lateral")[k, 0]),
                            "advantage_pct": float(advantage_pct(wd[law], wd["passive"]))})
        return out

    def to_csv_text(self) -> str:
        """``results.csv``: :data:`RESULT_COLUMNS`, 10 significant digits, empty where a
        column does not apply."""
        def cell(v):
            if v is None:
                return ""
            if isinstance(v, float):
                return f"{v:.10g}"
            return str(v)

        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(RESULT_COLUMNS)
        for row in self.rows():
            w.writerow([cell(row[c]) for c in RESULT_COLUMNS])
        return buf.getvalue()

    def claims_records(self) -> list[dict[str, Any]]:
        """``claims.json``: per claim, the paper's value and each chain's."""
        base = self.baseline
        out = []
        for claim in _REDUCTION_CLAIMS:
            ref = base.claim(claim.id) if base is not None else None
            per_chain = []
            for cr in self.chains:
                c = cr.claim(claim.id)
                per_chain.append({
                    "chain": cr.name, "status": cr.status,
                    "ours_pct": None if c is None else _num(c.ours),
                    "survives": None if c is None else bool(c.holds),
                    "change_vs_ideal_pp": (None if c is None or ref is None
                                           else _num(c.ours - ref.ours))})
            out.append({"id": claim.id, "statement": claim.statement, "paper_pct": claim.paper,
                        "measure": claim.measure,
                        "rule": "survives if the new law still lowers the quantity (a "
                                "negative percentage, the paper's sign)",
                        "ideal_pct": None if ref is None else _num(ref.ours),
                        "chains": per_chain})
        return out


def _num(x: float) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None
