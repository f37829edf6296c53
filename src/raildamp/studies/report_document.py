"""The reproduction report as a :class:`~raildamp.studies._document.Document`: the
summary, the claims with their rules and explanations, the figures with their captions and
notes (the start-up transient, the 14.6 Hz magnitudes, the damping coefficient), the
sensitivity table and its reading, the method and parameters, and the files and provenance
sections every report ends with (:func:`files_and_provenance`).
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from ..parameters import PARAMETER_UNITS as _UNITS
from ..parameters import ParameterSet
from ._document import Document
from .claims import PERCENTAGE_CONVENTION, SIGN_ONLY_PP, resonance_floor_hz
from .report_claims import CLAIM_HEADERS, _claim_rows, _minus, _row_class, _short, paper_text
from .report_figures import FIGURES, GROUPS, _history_stats, _region_shares, _variant
from .reproduce import Reproduction

__all__ = ["PAPER", "files_and_provenance"]

PAPER = ("Shiao, Y.; Huynh, T.-H. New Mixed Skyhook and Displacement–Velocity Control for "
         "Improving the Effectiveness of Vibration Isolation in the Lateral Suspension System of "
         "a Railway Vehicle. Appl. Sci. 2024, 14(24), 11680. "
         "[doi:10.3390/app142411680](https://doi.org/10.3390/app142411680)")


def _changed_parameters(params: ParameterSet) -> list[str]:
    ref = ParameterSet().to_dict()
    new = params.to_dict()
    out = []
    for sec in ("vehicle", "damper", "control"):
        keys = set(ref[sec]) | set(new[sec])
        for k in sorted(keys):
            if ref[sec].get(k) != new[sec].get(k):
                out.append(f"{k} = {new[sec].get(k, 'crossover')} (paper reading: "
                           f"{ref[sec].get(k, 'crossover')})")
    return out


def _parameter_rows(repro: Reproduction) -> list[list[str]]:
    rows = []
    d = repro.params.to_dict()
    inp = repro.input_params.control
    for sec in ("vehicle", "damper", "control"):
        for k, v in d[sec].items():
            if isinstance(v, list):
                v = ", ".join(f"{x:g}" for x in v)
            elif isinstance(v, float):
                v = f"{v:.4g}" if k in ("fc_hz", "fcn_hz") else f"{v:g}"
            note = ""
            if k in ("fc_hz", "fcn_hz") and getattr(inp, k) is None:
                note = repro.main.crossover_source(k)
            rows.append([sec, k, str(v), _UNITS.get(k, ""), note])
    return rows


def _fmt_s(seconds: float) -> str:
    return f"{seconds:.1f} s"


def _summary(repro: Reproduction) -> str:
    claims = repro.claims
    held = [c for c in claims if c.holds]
    failed = [c.id for c in claims if not c.holds]
    s = repro.settings
    fc, fcn = repro.params.control.fc_hz, repro.params.control.fcn_hz
    text = (f"All seven laws of the paper were run on {len(s.frequency_hz)} frequencies from "
            f"{s.frequency_hz[0]:g} to {s.frequency_hz[-1]:g} Hz, {s.duration:g} s per "
            f"frequency at dt = {s.dt * 1e3:g} ms ({s.evaluation} evaluation), with fc = "
            f"{fc:.3f} Hz and fcn = {fcn:.3f} Hz. **{len(held)} of {len(claims)} claims "
            f"hold**")
    text += f"; not holding: {', '.join(failed)}." if failed else "."
    pct = [c for c in claims if c.unit == "%" and not isinstance(c.paper, str)]
    off = [c for c in pct if c.differs]
    if off:
        text += (" Every percentage at 14.6 Hz has the paper's sign (a reduction), but "
                 if all(c.holds for c in pct) else " Of the percentages at 14.6 Hz, ")
        text += ("the size differs by more than 1 percentage point for " +
                 ", ".join(f"{c.id} ({_minus(f'{c.ours:+.1f}')} % vs "
                           f"{_minus(f'{float(c.paper):+.2f}')} %)" for c in off) + ".")
        far = [c.id for c in off if abs(c.difference) > 10.0]
        if far:
            text += (f" The sizes of {', '.join(far)} are not reproduced (more than 10 points "
                     "off); the section below says what may explain it, without tuning any "
                     "parameter to the paper's numbers.")
    return text


def _readings() -> list[str]:
    return [
        "Model: paper Eq. 1 and Table 1; the MR damper is an ideal coefficient c(t) ∈ "
        "[cmin, cmax] that replaces cs (paper Sec. 2.1; raildamp's docs/conventions.md, "
        "\"Model and state\").",
        "Input: stepped sine, one run per frequency, yw = A·sin(2πft), A = 5 mm, from rest "
        "(paper Sec. 2.2: 0.1–20 Hz, ±5 mm, fixed step 0.001 s, 100 s).",
        "Integration: classical RK4 at a fixed step; `stage` evaluation (the law at every RK4 "
        "stage) by default; ÿ1 for the selector from the end of the previous step.",
        "Metrics: RMS over the samples after each step of the whole window; H = √(∫ÿ1²/∫ÿw²) = "
        "RMS(ÿ1)/RMS(ÿw) (raildamp's default reading of the paper's Eq. 2, Sec. 2.3; the "
        "literal reading is a sensitivity run).",
        "α = (1, 3, 6, 8) on T = (0.0075, 0.025, 0.1) m/s and β = (1, 1.25, 1.5, 1.75, 2) on "
        "L = (0.0075, 0.025, 0.05, 0.1) m/s, read off the paper's Figs. 2b and 5 (not in its "
        "text; α2 is not stated); regions chosen by the instantaneous |ẏ1|.",
        "Every open point of the paper and the reading raildamp takes is listed in raildamp's "
        "docs/readings.md (shipped with the source).",
        "fc (SH vs DV) and fcn (new SH vs new DV), unless given: the first crossing of the "
        "two transmissibility curves above the carbody resonance, linearly interpolated, on "
        "the paper's protocol (0.1–20 Hz, 200 frequencies, 100 s, dt = 1 ms, stage "
        "evaluation) whatever the run's grid or reading, as in every raildamp command "
        "(docs/conventions.md); the same in every sensitivity run.",
    ]


def _build_document(repro: Reproduction, figures: dict[str, bytes], fig_paths: dict[str, str],
                    files: list[str], timings: dict[str, float]) -> Document:
    doc = Document()
    s = repro.settings
    doc.h(1, "Reproduction of Shiao & Huynh (2024): new mixed skyhook / displacement–velocity "
             "control")
    command = "raildamp reproduce" + (" --quick" if s.mode == "quick" else "")
    doc.p(f"{PAPER}. Reproduced with raildamp {repro.provenance.get('raildamp', '?')} by "
          f"`{command}`.")
    if s.mode == "quick":
        doc.p(f"**Quick look, not the paper's protocol**: {len(s.frequency_hz)} frequencies and "
              f"{s.duration:g} s runs (the paper: 0.1–20 Hz, 100 s). The start-up transient "
              "weighs more in short runs, so the numbers differ from the full run (fc and fcn "
              "are the full run's); run `raildamp reproduce` for the real figures.", "banner")
    changed = _changed_parameters(repro.input_params)
    if changed:
        doc.p("**Parameters differ from the paper's reading** (--params or options): "
              + "; ".join(changed) + ". The paper's values in the claims table are still the "
              "paper's, for the paper's parameters.", "banner")
    doc.p(_summary(repro))

    doc.h(2, "Claims of the paper", "claims-section")
    doc.p(f"Every claim of the paper (its Sec. 3–5) with the paper's value, ours, the "
          f"difference and whether it holds. Convention: {PERCENTAGE_CONVENTION}. A percentage "
          "claim holds when its sign matches the paper's (the exact figures may not be "
          "reachable, since α, β, fc and other points are not stated); its difference is in "
          "percentage points (pp), and **yes (sign only)** marks a percentage more than "
          f"{SIGN_ONLY_PP:g} pp from the paper's: the direction is reproduced, the size is "
          "not. A qualitative claim holds when the numeric test in the last column passes; "
          "the rules are listed below the table.")
    claims = repro.claims
    doc.table(CLAIM_HEADERS, _claim_rows(claims), "claims",
              row_classes=[_row_class(c) for c in claims])
    doc.h(3, "Rules")
    doc.ul([f"**{c.id}**: ours = {c.measure}; holds if {c.rule}." for c in claims])
    differ = [c for c in claims if c.differs]
    if differ:
        doc.h(3, "Where ours differs, and what may explain it")
        seen: dict[str, list[str]] = {}
        for c in differ:
            seen.setdefault(c.explanation, []).append(c.id)
        for text, ids in seen.items():
            doc.p(f"**{', '.join(ids)}**: {text}")

    doc.h(2, "Figures")
    captions = _captions(repro)
    for fig_id, _stem, title in FIGURES:
        if fig_id in figures:
            doc.h(3, title)
            doc.figure(fig_id, figures[fig_id], fig_paths[fig_id], captions[fig_id], title)
            if fig_id in _TRANSIENT_FIGURES:
                doc.p(_transient_text(repro, _TRANSIENT_FIGURES[fig_id]), "note")
            if fig_id == "damping":
                doc.p(_damping_text(repro))
                doc.p(_magnitudes_text(repro), "note")

    doc.h(2, "Sensitivity: which conclusions are robust", "sensitivity-section")
    doc.p("The whole study (all seven laws, every claim) under other readings of the paper's "
          "open points (raildamp's docs/readings.md), one change at a time, with the same "
          f"controllers: fc = {repro.params.control.fc_hz:.3f} Hz and fcn = "
          f"{repro.params.control.fcn_hz:.3f} Hz in every reading (the selector policy of "
          "docs/conventions.md):")
    doc.ul([f"**{r.label}** (`{r.name}`): {r.description}." for r in repro.variants])
    runs = (repro.main, *repro.variants)
    headers = ["claim", "paper"] + [r.label for r in runs]
    rows = []
    for k, c in enumerate(claims):
        rows.append([f"{c.id} {c.statement}", paper_text(c)] +
                    [_short(r.claims[k]) for r in runs])
    for law in ("sh-dv", "new-sh-dv"):
        from ..plotting.paper_figures import law_label

        rows.append([f"RMS y1 of {law_label(law)} at 14.6 Hz [mm]", "–"] +
                    [f"{1e3 * r.curves.at('rms_displacement_m', law, 14.6):.2f}" for r in runs])
    doc.table(headers, rows, "sensitivity",
              caption="Ours under each reading (✓ holds, ✗ does not).")
    doc.p(_robustness_text(repro))
    doc.p(_sampled_text(repro))

    doc.h(2, "How this was run", "method")
    doc.ul(_readings())
    doc.table(["section", "parameter", "value", "unit", "note"], _parameter_rows(repro),
              "parameters", caption="Parameters (SI units) of the main study.")
    doc.p(f"Grid: {len(s.frequency_hz)} frequencies, {s.frequency_hz[0]:g}–"
          f"{s.frequency_hz[-1]:g} Hz (the claims' frequencies 1.5, 6.2, 6.6, 7.0 and 14.6 Hz "
          f"are grid points). Duration {s.duration:g} s per frequency, dt = {s.dt:g} s, "
          f"amplitude {s.amplitude * 1e3:g} mm.")

    files_and_provenance(doc, files, repro.provenance, timings)
    return doc


def files_and_provenance(doc: Document, files: Sequence[str], prov: dict[str, Any],
                         timings: dict[str, float]) -> None:
    """The last two sections of every report: the files beside it, versions and timings."""
    doc.h(2, "Files")
    doc.p("Beside this report (links relative to its folder); every column of the CSV files "
          "is described in raildamp's docs/outputs.md.")
    doc.ul([f"[`{name}`]({name})" for name in files])

    doc.h(2, "Provenance and timings")
    doc.p(f"raildamp {prov.get('raildamp')}, Python {prov.get('python')}, numpy "
          f"{prov.get('numpy')}, numba {prov.get('numba')} ({prov.get('threads')} threads), "
          f"{prov.get('platform')}. Full details in `provenance.json`.")
    doc.table(["stage", "wall time"], [[k, _fmt_s(v)] for k, v in timings.items()], "timings")


def _captions(repro: Reproduction) -> dict[str, str]:
    c = repro.params.control
    s = repro.settings
    where = (f"{len(s.frequency_hz)} frequencies, {s.duration:g} s runs, dt = {s.dt * 1e3:g} ms, "
             f"{s.evaluation} evaluation")
    return {
        "fig2": "Speed regions of new SH (thresholds T) drawn over the RMS carbody velocity of "
                "the passive suspension, with the points where the curve crosses them, and "
                f"the contribution coefficient α = ({', '.join(f'{a:g}' for a in c.alpha)}) per "
                "region (raildamp's reading of the paper's Fig. 2b, docs/readings.md; α2 is not "
                "stated in the paper).",
        "fig3": f"Transmissibility H = RMS(ÿ1)/RMS(ÿw) of passive, SH and new SH ({where}).",
        "fig4": "RMS carbody displacement, velocity and acceleration of passive, SH and new SH.",
        "fig5": "Speed regions of new DV (thresholds L) over the passive RMS carbody velocity, "
                f"and β = ({', '.join(f'{b:g}' for b in c.beta)}) per region (raildamp's "
                "reading of the paper's Fig. 5, docs/readings.md).",
        "fig6": "Transmissibility of passive, DV and new DV: DV's peak near 6.6 Hz is a "
                "subharmonic response (it stays when dt is halved: see the sensitivity table), "
                "removed by new DV.",
        "fig7": "RMS carbody displacement, velocity and acceleration of passive, DV and new DV.",
        "fig8": f"Transmissibility of passive, mixed SH–DV (fc = {c.fc_hz:.3f} Hz) and new "
                f"mixed SH–DV (fcn = {c.fcn_hz:.3f} Hz).",
        "fig9": "RMS carbody displacement, velocity and acceleration of passive, mixed SH–DV "
                "and new mixed SH–DV.",
        "damping": f"Damping coefficient c(t), relative velocity across the damper, "
                   f"suspension stroke and carbody acceleration of SH and new SH over the last "
                   f"{s.history_window_s:g} s of the {s.history_frequency_hz:g} Hz run.",
        "sensitivity": "Mixed SH–DV and new mixed SH–DV under stage (solid) and sampled "
                       "(dashed) evaluation, and the mixed-law group under the literal Eq. 2 "
                       "(√(∫ÿ1²/∫yw²), in s⁻²), where the bogie peak dominates the curve.",
    }


#: The transmissibility figures, with the laws each shows: the start-up transient note.
_TRANSIENT_FIGURES = {"fig3": GROUPS["sh"], "fig6": GROUPS["dv"], "fig8": GROUPS["mixed"]}


def _transient_text(repro: Reproduction, laws: Sequence[str]) -> str:
    """Why the curves rise at the lowest frequencies, with this run's numbers."""
    from ..plotting.paper_figures import law_label

    c = repro.main.curves
    f0 = float(c.frequency_hz[0])
    floor = resonance_floor_hz(repro.params)
    whole = ", ".join(f"{law_label(l)} {c.at('transmissibility', l, f0):.2f}" for l in laws)
    text = (f"**The left edge is a start-up transient, not a resonance.** Every run starts from "
            f"rest, and H is taken over the whole {repro.settings.duration:g} s window, as in "
            f"the paper. Below about {floor:.2g} Hz (half the first mode) the input "
            f"acceleration ÿw = −A·ω²·sin(ωt) is so small that the free vibration the start "
            f"sets off near the carbody mode dominates RMS(ÿ1): at {f0:g} Hz, H over the whole "
            f"window is {whole}")
    settled = _variant(repro, "settled")
    if settled is not None:
        s = settled.curves
        steady = ", ".join(f"{law_label(l)} {s.at('transmissibility', l, f0):.2f}"
                           for l in laws)
        text += (f", but over the second half of each run ({settled.label}, the sensitivity "
                 f"section) {steady}")
    text += (f"; in steady state the suspension moves with the input there (H → 1). The claims "
             f"search resonance peaks and compare laws at low frequency only from {floor:.2g} Hz "
             f"up, so no claim rests on this artefact.")
    return text


def _magnitudes_text(repro: Reproduction) -> str:
    """Why the 14.6 Hz magnitudes are so large: the bogie mode of the paper's model."""
    from ..models import QuarterLateralModel
    from ..plotting.paper_figures import law_label

    f = repro.settings.history_frequency_hz
    res = repro.main.sweep.result
    j = int(np.argmin(np.abs(np.asarray(res.frequency_hz) - f)))
    model = QuarterLateralModel(repro.params.vehicle)
    d, v = repro.params.damper, repro.params.vehicle
    zeta = {name: model.damped_modes(c)[1].damping_ratio
            for name, c in (("cmin", d.cmin), ("cmax", d.cmax), ("cs", v.secondary_damping))}
    amp = repro.settings.amplitude

    def of(law: str) -> str:
        i = res.index(law)
        return (f"{law_label(law)}: RMS stroke {1e3 * res.rms_stroke_m[i, j]:.0f} mm (peak "
                f"{1e3 * res.peak_stroke_m[i, j]:.0f} mm), {res.energy_j[i, j] / 1e6:.0f} MJ "
                f"dissipated")

    peak_vr = max(float(np.max(np.abs(h["vr_m_s"]))) for h in repro.history.values())
    return (
        f"**How large these numbers are, and why.** At {f:g} Hz the relative velocity across "
        f"the damper reaches ±{peak_vr:.0f} m/s in the window above, and over the "
        f"{repro.settings.duration:g} s run from a {1e3 * amp:g} mm input: "
        + "; ".join(of(l) for l in ("sh", "new-sh", "passive") if l in res.laws) + ". "
        "No real vehicle moves like this (a lateral suspension meets its bump stops a few "
        "centimetres out, and the wheel–rail contact damps the bogie). The numbers follow "
        "from the paper's model (Eq. 1, Table 1): it has no primary damping and no wheel–rail "
        "contact, so the only damping of the bogie mode is the secondary damper, and that mode "
        f"has a damping ratio ζ = {zeta['cmin']:.4f} at cmin ({zeta['cs']:.3f} with the passive "
        f"cs, {zeta['cmax']:.3f} at cmax). Driven at its resonance the bogie swings on the "
        "primary spring, and a law that sits at cmin much of the cycle lets it. The 14.6 Hz "
        "claims (2b, 3a–3b, 4e, 5c–5d, 6b–6d) compare the laws in this model: they say which "
        "law damps its bogie resonance better, not what a passenger would feel on a real "
        "vehicle.")


def _trend(a: float, b: float) -> str:
    if math.isclose(a, b, rel_tol=0.02):
        return "stays about the same"
    return "falls" if b < a else "rises"


def _damping_text(repro: Reproduction) -> str:
    sh, new = _history_stats(repro, "sh"), _history_stats(repro, "new-sh")
    p = repro.params.control
    h = repro.history["new-sh"]
    shares = _region_shares(h["v1_m_s"], p.alpha_thresholds_m_s)
    k = int(np.argmax(shares))
    f = repro.settings.history_frequency_hz
    return (
        f"What the figure shows at {f:g} Hz: SH's coefficient is csky·ẏ1/vr, small whenever "
        f"the relative velocity vr = ẏ1 − ẏ2 is large compared with the carbody's, as near the "
        f"bogie mode; over this window it averages {sh['mean_c'] / 1e3:.1f} kN·s/m and sits at "
        f"cmin {100 * sh['at_cmin']:.0f} % of the time. New SH multiplies csky by α: the "
        f"carbody speed spends {100 * shares[k]:.0f} % of the window in region {k + 1} "
        f"(α{k + 1} = {p.alpha[k]:g}), so its coefficient averages "
        f"{new['mean_c'] / 1e3:.1f} kN·s/m (at cmin {100 * new['at_cmin']:.0f} % of the time). "
        f"The extra damping acts on the bogie mode: the RMS relative velocity "
        f"{_trend(sh['rms_vr'], new['rms_vr'])} from {sh['rms_vr']:.2f} to "
        f"{new['rms_vr']:.2f} m/s and the RMS suspension stroke from "
        f"{1e3 * sh['rms_stroke']:.0f} to {1e3 * new['rms_stroke']:.0f} mm, so the secondary "
        f"spring force on the carbody {_trend(sh['rms_spring'], new['rms_spring'])} "
        f"({sh['rms_spring'] / 1e3:.0f} → {new['rms_spring'] / 1e3:.0f} kN RMS) while the "
        f"damper force {_trend(sh['rms_force'], new['rms_force'])} "
        f"({sh['rms_force'] / 1e3:.0f} → {new['rms_force'] / 1e3:.0f} kN RMS); the carbody "
        f"acceleration {_trend(sh['rms_a1'], new['rms_a1'])} from {sh['rms_a1']:.2f} to "
        f"{new['rms_a1']:.2f} m/s² RMS.")


def _robustness_text(repro: Reproduction) -> str:
    runs = (repro.main, *repro.variants)
    robust, flips = [], []
    for k, c in enumerate(repro.claims):
        states = {r.label: r.claims[k].holds for r in runs}
        if len(set(states.values())) == 1:
            robust.append(f"{c.id} ({'holds' if c.holds else 'fails'})")
        else:
            changed = [lab for lab, h in states.items() if h != c.holds]
            flips.append(f"{c.id} ({'holds' if c.holds else 'fails'} by default, not under "
                         f"{', '.join(changed)})")
    text = ("Same verdict under every reading: " + ", ".join(robust) + "."
            if robust else "No claim keeps its verdict under every reading.")
    if flips:
        text += " Verdict changes: " + "; ".join(flips) + "."
    literal = _variant(repro, "eq2-literal")
    if literal is not None:
        same = all(a.ours == b.ours or (math.isclose(a.ours, b.ours, rel_tol=1e-9))
                   for a, b in zip(repro.claims, literal.claims)
                   if a.id not in ("2a", "5a"))
        if same:
            text += (" The literal Eq. 2 reading leaves every ratio and percentage unchanged "
                     "(a ratio of two controllers' H at one frequency is a ratio of their RMS "
                     "accelerations whichever denominator is used); only the shape of the "
                     "curves changes.")
    return text


def _sampled_text(repro: Reproduction) -> str:
    sampled = _variant(repro, "sampled")
    if sampled is None:
        return ""
    m, s = repro.main.curves, sampled.curves
    d0, d1 = (1e3 * x.at("rms_displacement_m", "sh-dv", 14.6) for x in (m, s))
    n0, n1 = (1e3 * x.at("rms_displacement_m", "new-sh-dv", 14.6) for x in (m, s))
    return (f"Evaluation mode: at 14.6 Hz the RMS carbody displacement of mixed SH–DV "
            f"is {d0:.2f} mm with stage evaluation and {d1:.2f} mm with sampled evaluation "
            f"(×{d1 / d0:.1f}); that of new mixed SH–DV is {n0:.2f} and {n1:.2f} mm "
            f"(×{n1 / n0:.2f}). The conventional mixed law's selector can drift into "
            "low-frequency carbody motion when the law is held over each step; the new mixed "
            "law is far less sensitive. Claims 6b–6d compare against mixed SH–DV and so move "
            "with it.")
