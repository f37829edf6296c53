"""Synthesis, evaluation and file I/O of track irregularity profiles.

Conventions
-----------
* Positions x [m] along the track; the irregularity η(x) is in m (rad for an angle
  spectrum such as the German cross level, see :attr:`TrackIrregularity.unit`).
* Spectra are one-sided spatial PSDs S(Ω) in m²/(rad/m), Ω [rad/m] (see
  :mod:`raildamp.excitation.spectra`), so Var[η] = ∫ S(Ω) dΩ over the band.
* At constant speed V [m/s] the time signal is η(V·t); variance is conserved and a
  wavenumber n = Ω/2π [1/m] maps to the temporal frequency f = V·n [Hz],
  S_t(f) = S(n)/V (docs/ride-comfort.md, "At speed").

Methods
-------
``"cosines"`` (Shinozuka-type random-phase sum, docs/ride-comfort.md, "Synthesis")::

    η(x) = Σ_k a_k cos(Ω_k x + φ_k),  a_k = sqrt(2 S(Ω_k) ΔΩ),  φ_k ~ U[0, 2π)

with N equal bins of width ΔΩ over [2π/λ_max, 2π/λ_min] and Ω_k drawn uniformly inside bin k.
The jitter matters: with fixed bin centres the profile is periodic with period 2π/ΔΩ
(about 1 km for 4000 bins over 1-120 m), so a long simulated track would repeat itself.
The sum is stored, so the profile (and its derivatives) is exact at any position.

``"ifft"`` (TTB-2D ``B19_GenerateProfile.m``-type): the same sum on the FFT grid
Ω_m = 2πm/(N·dx) with deterministic amplitudes sqrt(2 S(Ω_m) ΔΩ), DC and Nyquist zeroed and
random phases, obtained with one inverse real FFT of length N. Over the record its variance
is exactly Σ a_m²/2; the profile is periodic with the record length (no truncation).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._io import atomic_write_text
from ..errors import ConfigError, ParameterError, did_you_mean
from .spectra import TrackSpectrum, get_spectrum

__all__ = [
    "METHODS",
    "TrackIrregularity",
    "SpatialPSD",
    "synthesize_irregularity",
    "read_irregularity_csv",
    "speed_kmh_to_m_s",
]

METHODS = ("cosines", "ifft")
_TWO_PI = 2.0 * math.pi
_CHUNK_ELEMENTS = 1 << 21  # positions × components evaluated at once (direct path)
_BLOCK = 256  # block length of the fast uniform-grid evaluation


def speed_kmh_to_m_s(speed_kmh):
    """Convert a speed from km/h to m/s (÷ 3.6); refuses non-finite input.

    Parameters
    ----------
    speed_kmh : float or array_like
        Speed [km/h].

    Returns
    -------
    float or ndarray
        Speed [m/s].
    """
    v = np.asarray(speed_kmh, dtype=float)
    if not np.all(np.isfinite(v)):
        raise ParameterError("speed_kmh must be finite")
    out = v / 3.6
    return float(out) if out.ndim == 0 else out


def _column_name(component: str, unit: str) -> str:
    return f"{component.replace('-', '_')}_{unit}"


_CSV_COLUMNS = {
    _column_name(c, u): c
    for c in ("alignment", "vertical", "cross-level", "gauge")
    for u in ("m", "rad")
    if not (u == "rad" and c != "cross-level")
}


# ------------------------------------------------------------------ cosine-sum kernels


def _uniform_step(x: np.ndarray) -> float | None:
    """Step of ``x`` if it is a uniform increasing grid, else None.

    Uniform means within 1e-9 of a step of ``x[0] + i·step``, or within the rounding of the
    positions themselves (a few ulp of the largest ``|x|``): a long grid computed as
    ``V·t`` drifts by that much, and must not fall back to the N×K direct sum.
    """
    if x.size < 2:
        return None
    step = (x[-1] - x[0]) / (x.size - 1)
    if not step > 0.0:
        return None
    dev = np.max(np.abs(x - (x[0] + step * np.arange(x.size))))
    rounding = 8.0 * np.finfo(float).eps * max(abs(float(x[0])), abs(float(x[-1])))
    return float(step) if dev <= 1e-9 * step + rounding else None


def _cosine_sum(x: np.ndarray, amp: np.ndarray, omega: np.ndarray, phase: np.ndarray):
    """Σ_k amp_k cos(omega_k x + phase_k) for a 1-D array ``x``.

    On a long uniform grid the sum is evaluated as Re[E @ C] with E[i, k] = exp(jΩ_k i dx)
    (one block of positions) and C[k, b] = a_k exp(j(Ω_k x_b + φ_k)) (block starts): two
    real matrix products instead of N·K cosines, with the same rounding (1e-12 m level).
    """
    out = np.empty(x.size)
    step = _uniform_step(x) if x.size >= 4 * _BLOCK else None
    if step is None:
        rows = max(1, _CHUNK_ELEMENTS // max(1, omega.size))
        for i in range(0, x.size, rows):
            xs = x[i : i + rows]
            out[i : i + rows] = np.cos(np.multiply.outer(xs, omega) + phase) @ amp
        return out
    n_blocks = -(-x.size // _BLOCK)
    local = np.multiply.outer(np.arange(_BLOCK) * step, omega)
    e_re, e_im = np.cos(local), np.sin(local)
    starts_all = x[0] + np.arange(n_blocks) * (_BLOCK * step)
    cols = max(1, _CHUNK_ELEMENTS // max(1, omega.size))
    res = np.empty((n_blocks, _BLOCK))
    for j in range(0, n_blocks, cols):
        arg = np.multiply.outer(omega, starts_all[j : j + cols]) + phase[:, None]
        c_re, c_im = amp[:, None] * np.cos(arg), amp[:, None] * np.sin(arg)
        res[j : j + cols] = (e_re @ c_re - e_im @ c_im).T
    return res.ravel()[: x.size]


# ------------------------------------------------------------------------- results


@dataclass(frozen=True, eq=False)
class SpatialPSD:
    """Welch estimate of a spatial one-sided PSD in the common convention.

    Attributes
    ----------
    omega_rad_m : ndarray
        Spatial angular frequency Ω [rad/m].
    psd : ndarray
        One-sided S(Ω) [m²/(rad/m)] (unit² per rad/m).
    """

    omega_rad_m: np.ndarray
    psd: np.ndarray

    @property
    def wavenumber_1_m(self) -> np.ndarray:
        """n = Ω/2π [1/m]."""
        return self.omega_rad_m / _TWO_PI

    @property
    def psd_cycles(self) -> np.ndarray:
        """S(n) = 2π S(Ω) [m²/(1/m)]."""
        return _TWO_PI * self.psd


def _readonly(a) -> np.ndarray:
    arr = np.array(a, dtype=float, copy=True)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class TrackIrregularity:
    """One track irregularity profile η(x) sampled at ``position_m``.

    Attributes
    ----------
    position_m : ndarray, shape (N,)
        Strictly increasing positions [m].
    irregularity_m : ndarray, shape (N,)
        η at the positions, in :attr:`unit` (m; rad for an angle component).
    component : str
        ``"alignment"``, ``"vertical"``, ``"cross-level"`` or ``"gauge"``.
    method : str
        ``"cosines"``, ``"ifft"`` or ``"measured"``.
    spectrum_name : str or None
        Registry name of the generating spectrum (None for measured data).
    seed : int or None
        Seed of the generator (None when a caller-supplied ``rng`` was used or measured).
    band_wavelength_m : tuple of float or None
        (λ_min, λ_max) [m] of the synthesis band.
    amplitudes_m, wavenumbers_rad_m, phases_rad : ndarray or None
        a_k, Ω_k, φ_k of the cosine sum (``method == "cosines"`` only).
    target_rms_m : float or None
        sqrt(Σ a_k²/2), the r.m.s. of the synthesized process (cosines, ifft).
    unit : str
        ``"m"`` or ``"rad"``.
    """

    position_m: np.ndarray
    irregularity_m: np.ndarray
    component: str = "alignment"
    method: str = "measured"
    spectrum_name: str | None = None
    seed: int | None = None
    band_wavelength_m: tuple[float, float] | None = None
    amplitudes_m: np.ndarray | None = None
    wavenumbers_rad_m: np.ndarray | None = None
    phases_rad: np.ndarray | None = None
    target_rms_m: float | None = None
    unit: str = "m"

    def __post_init__(self):
        x, y = _readonly(self.position_m), _readonly(self.irregularity_m)
        if x.ndim != 1 or y.shape != x.shape or x.size < 2:
            raise ParameterError("position_m and irregularity_m must be 1-D, same length >= 2")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ParameterError("position_m and irregularity_m must be finite")
        if np.any(np.diff(x) <= 0.0):
            raise ParameterError("position_m must be strictly increasing")
        object.__setattr__(self, "position_m", x)
        object.__setattr__(self, "irregularity_m", y)
        parts = (self.amplitudes_m, self.wavenumbers_rad_m, self.phases_rad)
        if any(p is not None for p in parts):
            if any(p is None for p in parts):
                raise ParameterError("amplitudes, wavenumbers and phases go together")
            arrs = [_readonly(p) for p in parts]
            if any(a.ndim != 1 or a.shape != arrs[0].shape for a in arrs):
                raise ParameterError("cosine components must be 1-D arrays of one length")
            for name, a in zip(("amplitudes_m", "wavenumbers_rad_m", "phases_rad"), arrs):
                object.__setattr__(self, name, a)

    # ------------------------------------------------------------------ properties
    @property
    def alignment_m(self) -> np.ndarray:
        """Alias of :attr:`irregularity_m` for an alignment profile."""
        if self.component != "alignment":
            raise AttributeError(f"profile component is {self.component!r}, not 'alignment'")
        return self.irregularity_m

    @property
    def length_m(self) -> float:
        """Track length covered, last minus first position [m]."""
        return float(self.position_m[-1] - self.position_m[0])

    @property
    def rms_m(self) -> float:
        """Sample r.m.s. of the stored values (same unit as the profile)."""
        return float(np.sqrt(np.mean(self.irregularity_m**2)))

    @property
    def is_exact(self) -> bool:
        """True when the profile is a stored cosine sum (exact at any position)."""
        return self.amplitudes_m is not None

    # ------------------------------------------------------------------ evaluation
    def at_position(self, x_m, *, derivative: int = 0):
        """η (or dη/dx, d²η/dx²) at positions ``x_m`` [m].

        Exact for ``"cosines"`` (analytic derivatives Ω_k^d cos(· + dπ/2)); linear
        interpolation for ``"ifft"``/``"measured"``, derivatives from central differences
        (``numpy.gradient``) interpolated linearly.

        Raises
        ------
        ParameterError
            Positions outside the track (1e-9 relative tolerance), non-finite, or
            ``derivative`` not in {0, 1, 2}.
        """
        if derivative not in (0, 1, 2) or isinstance(derivative, bool):
            raise ParameterError(f"derivative must be 0, 1 or 2, got {derivative!r}")
        x = np.asarray(x_m, dtype=float)
        if not np.all(np.isfinite(x)):
            raise ParameterError("x_m must be finite")
        x0, x1 = self.position_m[0], self.position_m[-1]
        tol = 1e-9 * max(1.0, abs(x0), abs(x1))
        if x.size and (x.min() < x0 - tol or x.max() > x1 + tol):
            raise ParameterError(
                f"positions [{x.min():.6g}, {x.max():.6g}] m outside the track "
                f"[{x0:.6g}, {x1:.6g}] m"
            )
        flat = np.clip(x.ravel(), x0, x1)
        if self.is_exact:
            amp = self.amplitudes_m * self.wavenumbers_rad_m**derivative
            out = _cosine_sum(flat, amp, self.wavenumbers_rad_m,
                              self.phases_rad + derivative * (math.pi / 2))
        else:
            y = self.irregularity_m
            for _ in range(derivative):
                y = np.gradient(y, self.position_m)
            out = np.interp(flat, self.position_m, y)
        return float(out[0]) if x.ndim == 0 else out.reshape(x.shape)

    def time_signal(self, times_s, *, speed_m_s: float, offset_m: float = 0.0,
                    derivative: int = 0):
        """Time signal y_w(t) = η(offset_m + V·t) seen by a wheel at constant speed V.

        Parameters
        ----------
        times_s : array_like
            Times [s].
        speed_m_s : float
            V > 0 [m/s].
        offset_m : float
            Position at t = 0 [m]; a trailing axle L behind the leading one uses −L
            (so the track must start earlier), i.e. a lag τ = L/V.
        derivative : int
            0, 1 or 2: η, dη/dt = V·η', d²η/dt² = V²·η'' (units m, m/s, m/s²).

        Notes
        -----
        Variance is conserved; a wavenumber n maps to f = V·n and S_t(f) = S(n)/V
        (docs/ride-comfort.md, "At speed").
        """
        from ..parameters.speed import check_speeds_kmh

        v = float(speed_m_s)  # checked in km/h, kept as given (a round trip would round it)
        check_speeds_kmh(v * 3.6, what="speed_m_s × 3.6")
        if not math.isfinite(float(offset_m)):
            raise ParameterError("offset_m must be finite")
        t = np.asarray(times_s, dtype=float)
        if not np.all(np.isfinite(t)):
            raise ParameterError("times_s must be finite")
        return self.at_position(float(offset_m) + v * t, derivative=derivative) * v**derivative

    def signal_at_speed(self, *, speed_m_s: float, offset_m: float = 0.0,
                        derivative: int = 0):
        """Callable ``t -> time_signal(t, speed_m_s=..., ...)``, e.g. for ``SampledInput``."""
        self.time_signal(np.zeros(0), speed_m_s=speed_m_s, offset_m=offset_m,
                         derivative=derivative)  # validate now, not at first call
        return functools.partial(self.time_signal, speed_m_s=speed_m_s, offset_m=offset_m,
                                 derivative=derivative)

    # ------------------------------------------------------------------ analysis, I/O
    def welch_psd(self, *, nperseg: int | None = None, window: str = "hann") -> SpatialPSD:
        """Welch estimate of the spatial one-sided PSD in the common convention.

        ``scipy.signal.welch`` with fs = 1/dx gives S(n) [m²/(1/m)]; it is returned as
        S(Ω) = S(n)/(2π) at Ω = 2πn. Needs a uniform grid. Default ``nperseg``: the largest
        power of two <= N/8 (at least 256, at most N).
        """
        from scipy import signal  # lazy: keeps `import raildamp` fast
        step = _uniform_step(self.position_m)
        if step is None:
            raise ParameterError("welch_psd needs uniformly spaced positions; resample first")
        n = self.position_m.size
        if nperseg is None:
            nperseg = min(n, max(256, 1 << max(0, int(math.log2(max(n // 8, 1))))))
        if not (isinstance(nperseg, (int, np.integer)) and 8 <= nperseg <= n):
            raise ParameterError(f"nperseg must be an integer in [8, {n}], got {nperseg!r}")
        f, s_n = signal.welch(self.irregularity_m, fs=1.0 / step, window=window,
                              nperseg=int(nperseg), detrend="constant")
        return SpatialPSD(omega_rad_m=_TWO_PI * f, psd=s_n / _TWO_PI)

    def to_csv(self, path) -> Path:
        """Write ``position_m,<component>_<unit>`` (``position_m,alignment_m`` for alignment).

        Values use 17 significant digits (exact round trip). The file is written to a
        temporary file in the same directory, then moved into place with ``os.replace``.
        """
        path = Path(path)
        header = f"position_m,{_column_name(self.component, self.unit)}\n"
        lines = [header] + [f"{a:.17g},{b:.17g}\n"
                            for a, b in zip(self.position_m, self.irregularity_m)]
        atomic_write_text(path, "".join(lines))
        return path


def read_irregularity_csv(path) -> TrackIrregularity:
    """Read a profile written by :meth:`TrackIrregularity.to_csv` (``method="measured"``).

    The first line must be exactly ``position_m,alignment_m`` (or another component column
    written by ``to_csv``, e.g. ``position_m,vertical_m``); every further line holds two
    finite numbers, positions strictly increasing, at least two rows, no blank lines.

    Parameters
    ----------
    path : str or path-like
        The CSV file.

    Returns
    -------
    TrackIrregularity
        The measured profile (positions [m], irregularity [m]).

    Raises
    ------
    ConfigError
        Unreadable file or bad content; the message names the file and line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read irregularity CSV ({exc})") from exc
    lines = text.splitlines()
    if not lines:
        raise ConfigError(f"{path}: empty file, expected header 'position_m,alignment_m'")
    head = lines[0].split(",")
    if len(head) != 2 or head[0] != "position_m" or head[1] not in _CSV_COLUMNS:
        raise ConfigError(
            f"{path}, line 1: header must be 'position_m,alignment_m' "
            f"(or position_m,<component>_<unit> as written by to_csv), got {lines[0]!r}"
        )
    component = _CSV_COLUMNS[head[1]]
    unit = head[1].rsplit("_", 1)[1]
    xs, ys = [], []
    for lineno, line in enumerate(lines[1:], start=2):
        fields = line.split(",")
        if len(fields) != 2:
            raise ConfigError(f"{path}, line {lineno}: expected 2 fields, got {line!r}")
        try:
            x, y = float(fields[0]), float(fields[1])
        except ValueError:
            raise ConfigError(f"{path}, line {lineno}: not a number in {line!r}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ConfigError(f"{path}, line {lineno}: non-finite value in {line!r}")
        if xs and x <= xs[-1]:
            raise ConfigError(
                f"{path}, line {lineno}: position {x!r} not greater than previous {xs[-1]!r}"
            )
        xs.append(x)
        ys.append(y)
    if len(xs) < 2:
        raise ConfigError(f"{path}: need at least 2 data rows, got {len(xs)}")
    return TrackIrregularity(position_m=np.array(xs), irregularity_m=np.array(ys),
                             component=component, method="measured", unit=unit)


# ------------------------------------------------------------------------- synthesis


def _make_rng(seed, rng) -> tuple[np.random.Generator, int | None]:
    if rng is not None:
        if seed is not None:
            raise ParameterError("give either seed or rng, not both")
        if not isinstance(rng, np.random.Generator):
            raise ParameterError("rng must be a numpy.random.Generator")
        return rng, None
    if seed is None:
        # 32 bits of OS entropy: short enough to type back, enough to replay a run
        seed = int(np.random.SeedSequence().generate_state(1, np.uint32)[0])
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed must be a non-negative integer, got {seed!r}")
    return np.random.default_rng(int(seed)), int(seed)


def synthesize_irregularity(
    spectrum: TrackSpectrum | str,
    *,
    length_m: float,
    dx_m: float = 0.05,
    wavelength_min_m: float = 1.0,
    wavelength_max_m: float = 120.0,
    method: str = "cosines",
    seed: int | None = None,
    rng: np.random.Generator | None = None,
    n_components: int = 4000,
) -> TrackIrregularity:
    """Synthesize a band-limited random irregularity profile from a one-sided PSD.

    Parameters
    ----------
    spectrum : TrackSpectrum or str
        Spectrum object, or a registry name (its alignment component).
    length_m : float
        Track length [m]; positions are 0, dx, …, floor(length/dx)·dx.
    dx_m : float
        Sampling step [m].
    wavelength_min_m, wavelength_max_m : float
        Band [m]; the PSD is zero outside 2π/λ_max <= Ω <= 2π/λ_min. λ_min >= 2·dx (no
        aliasing). The spectrum's ``valid_wavelength_m`` is not enforced (check it).
    method : {"cosines", "ifft"}
        See the module docstring.
    seed : int, optional
        Seed of ``numpy.random.default_rng``; drawn from OS entropy (32 bits, recorded) if
        neither ``seed`` nor ``rng`` is given.
    rng : numpy.random.Generator, optional
        Generator to draw from (then ``seed`` is recorded as None).
    n_components : int
        Number of cosines (``"cosines"`` only; ``"ifft"`` uses the FFT grid).

    Returns
    -------
    TrackIrregularity

    Notes
    -----
    Cosine sum: a_k = sqrt(2 S(Ω_k) ΔΩ), Var = Σ a_k²/2 ≈ ∫ S dΩ (one-sided S);
    draws: bin jitter U[0, 1) (N values), then phases U[0, 2π) (N values).
    IFFT: X_m = (N/2)·a_m·e^{jφ_m}, η = irfft(X, N), i.e. ``|X_m| = sqrt(S₂(n) N/dx)`` with the
    two-sided S₂(n) = S(n)/2 (docs/ride-comfort.md, "Synthesis").
    """
    if isinstance(spectrum, str):
        spectrum = get_spectrum(spectrum)
    if not isinstance(spectrum, TrackSpectrum):
        raise ParameterError("spectrum must be a TrackSpectrum or a registered name")
    if method not in METHODS:
        raise did_you_mean(method, METHODS, what="synthesis method")
    vals = {"length_m": length_m, "dx_m": dx_m, "wavelength_min_m": wavelength_min_m,
            "wavelength_max_m": wavelength_max_m}
    for key, val in vals.items():
        if not (isinstance(val, (int, float, np.floating, np.integer))
                and math.isfinite(val) and val > 0):
            raise ParameterError(f"{key} must be finite and > 0, got {val!r}")
    length_m, dx_m = float(length_m), float(dx_m)
    lam_lo, lam_hi = float(wavelength_min_m), float(wavelength_max_m)
    if lam_hi <= lam_lo:
        raise ParameterError(
            f"inverted wavelength window: wavelength_min_m={lam_lo!r} >= "
            f"wavelength_max_m={lam_hi!r}"
        )
    if lam_lo < 2.0 * dx_m:
        raise ParameterError(
            f"wavelength_min_m={lam_lo!r} < 2*dx_m={2 * dx_m!r}: would alias; "
            "reduce dx_m or raise wavelength_min_m"
        )
    if dx_m >= length_m:
        raise ParameterError(f"dx_m={dx_m!r} must be smaller than length_m={length_m!r}")
    if isinstance(n_components, bool) or not isinstance(n_components, (int, np.integer)) \
            or n_components < 1:
        raise ParameterError(f"n_components must be a positive integer, got {n_components!r}")
    gen, seed_used = _make_rng(seed, rng)

    n_pts = int(math.floor(length_m / dx_m + 1e-9)) + 1
    x = np.arange(n_pts) * dx_m
    om_lo, om_hi = _TWO_PI / lam_hi, _TWO_PI / lam_lo
    common = dict(component=spectrum.component, method=method, spectrum_name=spectrum.name,
                  seed=seed_used, band_wavelength_m=(lam_lo, lam_hi), unit=spectrum.value_unit)

    if method == "cosines":
        n = int(n_components)
        d_om = (om_hi - om_lo) / n
        omega = om_lo + (np.arange(n) + gen.random(n)) * d_om
        amp = np.sqrt(2.0 * spectrum.psd(omega) * d_om)
        phase = gen.uniform(0.0, _TWO_PI, n)
        y = _cosine_sum(x, amp, omega, phase)
        return TrackIrregularity(position_m=x, irregularity_m=y, amplitudes_m=amp,
                                 wavenumbers_rad_m=omega, phases_rad=phase,
                                 target_rms_m=float(np.sqrt(np.sum(amp**2) / 2.0)), **common)

    # ifft
    m = np.arange(n_pts // 2 + 1)
    omega = _TWO_PI * m / (n_pts * dx_m)
    d_om = _TWO_PI / (n_pts * dx_m)
    keep = (omega >= om_lo) & (omega <= om_hi) & (m > 0)
    if n_pts % 2 == 0:
        keep[-1] = False  # Nyquist bin has no phase freedom
    if not np.any(keep):
        raise ParameterError(
            f"no FFT bin (spacing {d_om:.3g} rad/m) falls in the band; lengthen the track"
        )
    phase = gen.uniform(0.0, _TWO_PI, m.size)
    amp = np.zeros(m.size)
    amp[keep] = np.sqrt(2.0 * spectrum.psd(omega[keep]) * d_om)
    spec = 0.5 * n_pts * amp * np.exp(1j * phase)
    y = np.fft.irfft(spec, n=n_pts)
    return TrackIrregularity(position_m=x, irregularity_m=y,
                             target_rms_m=float(np.sqrt(np.sum(amp**2) / 2.0)), **common)
