"""ISO 8608 random road profiles: classes A-H, two generators, and a class estimator.

Displacement PSD (one-sided, in cycles/m):  G_d(n) = G_d(n0) (n / n0)^-2,  n0 = 0.1 cycles/m.
Class k = 0..7 (A..H): geometric mean G_d(n0) = 16e-6 * 4^k m^3, limits 32e-6 * 4^(k-1) .. 32e-6 * 4^k.

Generators (both give a profile of distance x; a vehicle at speed v sees z(v t)):

``harmonic``
    z(x) = sum_i sqrt(2 G_d(n_i) dn) cos(2 pi n_i x + phi_i), phi_i ~ U(0, 2 pi), n_i at the centres
    of equal bins dn over [n_min, n_max] (default 0.011-2.83 cycles/m).  Each harmonic carries the
    variance A_i^2 / 2 = G_d(n_i) dn, so the one-sided PSD is G_d.  The road is analytic: height and
    slope are evaluated exactly at any x (an FFT-based chirp-z transform on uniform grids).

``white-noise``
    The first-order shaping filter, written in distance:
        dz/dx = -2 pi n00 z + 2 pi n0 sqrt(G_d(n0)) w(x),
    with w a white noise of ONE-SIDED PSD 1 (m^-1 per cycle/m).  The filter's gain is
    |H(n)|^2 = (2 pi n0)^2 G_d(n0) / ((2 pi n00)^2 + (2 pi n)^2) -> G_d(n0) (n0/n)^2 for n >> n00.
    Discretely, a white sequence of variance s^2 at spacing dx has one-sided PSD 2 s^2 dx on
    [0, 1/(2 dx)], so PSD 1 needs s^2 = 1/(2 dx); the increment over one step is then
    2 pi n0 sqrt(G_d(n0)) * dx * w_k = 2 pi n0 sqrt(G_d(n0)) * sqrt(dx / 2) * N(0, 1).
    Scaling by sqrt(dx) instead (a Wiener increment, i.e. two-sided PSD 1) doubles G_d(n0) - one
    class level too high by a factor 2; tests/test_roads_iso8608.py proves the level.
    The recursion is z_{k+1} = exp(-2 pi n00 dx) z_k + increment, z_0 = 0 (the road starts level;
    the long waves build up over about 1/(2 pi n00) = 14.5 m).  In time, with x = v t, the same
    filter reads dz/dt = -2 pi n00 v z + 2 pi n0 sqrt(G_d(n0) v) w(t) (v inside the square root).
    Between samples the road is linear (a :class:`TabulatedRoad`).

Left / right tracks: z_right = rho z_left + sqrt(1 - rho^2) z_2, z_2 an independent realisation
with the same spectrum (mixing the complex amplitudes for ``harmonic``, the driving noises for
``white-noise``).  Both tracks keep the class spectrum; their magnitude-squared coherence is rho^2,
independent of wavelength.  rho = 0 (default) gives independent tracks.  This constant-coherence mix
is a deliberate simplification: measured roads are more coherent at long wavelengths than at short
ones; ISO 8608 is not used here as a source for a left/right model.

Seeds: ``numpy.random.SeedSequence(seed).spawn(2)`` gives the left stream and the independent
stream, so the left track does not change when ``correlation`` changes.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy import signal

from mbs.errors import InputError
from mbs.roads.base import (DATA_DIR, TabulatedRoad, Road, as_x_array, check_finite,
                            check_positive, load_toml, toml_get)

CLASS_LETTERS = "ABCDEFGH"
N0 = 0.1  # reference spatial frequency, cycles/m (fixed by the standard)
CONFIG_PATH = DATA_DIR / "iso8608.toml"
METHODS = ("harmonic", "white-noise")


# ------------------------------------------------------------------ class table
def _class_index(letter: str) -> int:
    if not isinstance(letter, str) or len(letter) != 1 or letter.upper() not in CLASS_LETTERS:
        raise InputError(f"ISO 8608 class: expected one of {', '.join(CLASS_LETTERS)}, got {letter!r}")
    return CLASS_LETTERS.index(letter.upper())


def class_mean(letter: str) -> float:
    """Geometric-mean G_d(n0) of a class in m^3 (A 16e-6 ... H 262144e-6)."""
    return 16e-6 * 4.0 ** _class_index(letter)


def class_limits(letter: str) -> tuple[float, float]:
    """(lower, upper) G_d(n0) of a class in m^3; A starts at 0, H is open above (inf)."""
    k = _class_index(letter)
    lo = 0.0 if k == 0 else 32e-6 * 4.0 ** (k - 1)
    hi = math.inf if k == 7 else 32e-6 * 4.0 ** k
    return lo, hi


def classify(gd_n0: float) -> str:
    """Class letter of a level G_d(n0) (lower limit inclusive)."""
    g = check_positive(gd_n0, "gd_n0", "ISO 8608 classify")
    for letter in CLASS_LETTERS:
        lo, hi = class_limits(letter)
        if lo <= g < hi:
            return letter
    raise AssertionError("unreachable")


def psd(n, gd_n0: float, n0: float = N0) -> np.ndarray:
    """G_d(n) = G_d(n0) (n/n0)^-2 in m^3 (n in cycles/m, > 0)."""
    n = np.asarray(n, dtype=float)
    return gd_n0 * (n / n0) ** -2.0


# ---------------------------------------------------------------------- config
@lru_cache(maxsize=None)
def _config_cached(path: str) -> dict:
    data = load_toml(path)
    g = lambda key, kind: toml_get(data, key, path, kind)  # noqa: E731
    cfg = {
        "n0": g("spectrum.n0_cycles_per_m", "posfloat"),
        "n_range": (g("harmonic.n_min_cycles_per_m", "posfloat"), g("harmonic.n_max_cycles_per_m", "posfloat")),
        "oversample": g("harmonic.oversample", "posfloat"),
        "n00": g("white_noise.n00_cycles_per_m", "posfloat"),
        "dx_m": g("white_noise.dx_m", "posfloat"),
        "length_m": g("defaults.length_m", "posfloat"),
        "seed": g("defaults.seed", "int"),
        "method": g("defaults.method", "str"),
        "correlation": g("defaults.correlation", "nonneg"),
        "fade_in_m": g("defaults.fade_in_m", "nonneg"),
        "band": g("estimate.band_cycles_per_m", "pair"),
        "segment_m": g("estimate.segment_m", "posfloat"),
    }
    if cfg["n0"] != N0:
        raise InputError(f"{path}: key 'spectrum.n0_cycles_per_m' must be 0.1 (fixed by ISO 8608), got {cfg['n0']}")
    if not cfg["n_range"][0] < cfg["n_range"][1]:
        raise InputError(f"{path}: 'harmonic.n_min_cycles_per_m' must be < 'harmonic.n_max_cycles_per_m'")
    if cfg["method"] not in METHODS:
        raise InputError(f"{path}: key 'defaults.method' must be one of {METHODS}, got {cfg['method']!r}")
    if cfg["correlation"] > 1.0:
        raise InputError(f"{path}: key 'defaults.correlation' must be in [0, 1], got {cfg['correlation']}")
    return cfg


def config(path=None) -> dict:
    """The parameters of ``data/roads/iso8608.toml`` (or another file), checked."""
    return dict(_config_cached(str(path or CONFIG_PATH)))


# --------------------------------------------------------------- harmonic road
def _eval_sum(x: np.ndarray, n: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Re sum_i c_i exp(i 2 pi n_i x) for sorted unique x; chirp-z on the uniform part."""
    out = np.empty(x.size)
    todo = np.ones(x.size, dtype=bool)
    if x.size >= 256 and n.size >= 16:
        dx = float(np.median(np.diff(x)))
        # the median step of a long time-grid road is off by ~1e-12 relative, which adds up to more than
        # the on-grid tolerance over 1e5 points: refine it from the farthest point that is roughly on grid
        k0 = (x - x[0]) / dx
        near = np.flatnonzero(np.abs(k0 - np.round(k0)) < 1e-3)
        if near.size and round(k0[near[-1]]) > 0:
            dx = float((x[near[-1]] - x[0]) / round(k0[near[-1]]))
        k = (x - x[0]) / dx
        on_grid = np.abs(k - np.round(k)) < 1e-7
        kmax = int(round(k[on_grid].max()))
        if dx > 0 and on_grid.sum() >= 128 and kmax < 4 * x.size + 1024:
            dn = n[1] - n[0]
            i = np.arange(n.size)
            coef = c * np.exp(2j * np.pi * i * dn * x[0])
            y = signal.czt(coef, m=kmax + 1, w=np.exp(2j * np.pi * dn * dx), a=1.0)
            kk = np.round(k[on_grid]).astype(int)
            xg = x[on_grid]
            out[on_grid] = (np.exp(2j * np.pi * n[0] * xg) * y[kk]).real
            todo = ~on_grid
    idx = np.flatnonzero(todo)
    step = max(1, 2_000_000 // max(n.size, 1))
    for s in range(0, idx.size, step):
        j = idx[s:s + step]
        out[j] = (np.exp(2j * np.pi * np.outer(x[j], n)) @ c).real
    return out


class HarmonicRoad(Road):
    """Analytic two-track road z(x) = Re sum_i c_i exp(i 2 pi n_i (x - x_start)) on a uniform n grid,
    times an optional raised-cosine fade-in over the first ``fade_in_m`` metres."""

    profile_step_m = 0.02    # smooth undulations: an enveloping tyre's effective profile every 2 cm

    def __init__(self, n, c_left, c_right, length_m, *, name="harmonic", fade_in_m=0.0,
                 description="", meta=None):
        super().__init__(name, length_m, description=description, meta=meta)
        self.n = np.asarray(n, dtype=float)
        dn = np.diff(self.n)
        if self.n.ndim != 1 or self.n.size < 2 or not np.allclose(dn, dn[0], rtol=1e-9, atol=0):
            raise InputError(f"road {name!r}: harmonic frequencies must be a uniform grid")
        self.c = {"left": np.asarray(c_left, dtype=complex), "right": np.asarray(c_right, dtype=complex)}
        self.fade_in_m = check_positive(fade_in_m, "fade_in_m", f"road {name!r}", allow_zero=True)
        if self.fade_in_m > self.length_m:
            raise InputError(f"road {name!r}: fade_in_m ({fade_in_m}) must not exceed length_m ({length_m})")

    def _raw(self, x, side, deriv):
        xu, inv = np.unique(x.ravel(), return_inverse=True)
        c = self.c[side] * (2j * np.pi * self.n) if deriv else self.c[side]
        return _eval_sum(xu - self.x_start, self.n, c)[inv].reshape(x.shape)

    def _fade(self, x):
        if self.fade_in_m == 0.0:
            return np.ones_like(x), np.zeros_like(x)
        u = np.clip((x - self.x_start) / self.fade_in_m, 0.0, 1.0)
        w = 0.5 * (1.0 - np.cos(np.pi * u))
        dw = np.where(u < 1.0, 0.5 * np.pi / self.fade_in_m * np.sin(np.pi * u), 0.0)
        return w, dw

    def _height(self, x, side):
        w, _ = self._fade(x)
        return w * self._raw(x, side, False)

    def _slope(self, x, side):
        w, dw = self._fade(x)
        s = w * self._raw(x, side, True)
        if self.fade_in_m:
            s = s + dw * self._raw(x, side, False)
        return s


# ------------------------------------------------------------------ generation
def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"ISO 8608 road: key 'seed' must be an integer >= 0, got {seed!r}")
    return int(seed)


def _check_corr(rho) -> float:
    r = check_finite(rho, "correlation", "ISO 8608 road")
    if not 0.0 <= r <= 1.0:
        raise InputError(f"ISO 8608 road: key 'correlation' must be in [0, 1], got {rho!r}")
    return r


def harmonic_amplitudes(gd_n0: float, length_m: float, n_range=(0.011, 2.83), oversample: float = 1.0,
                        n0: float = N0) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies n_i (bin centres) and amplitudes sqrt(2 G_d(n_i) dn) of the harmonic method."""
    lo, hi = float(n_range[0]), float(n_range[1])
    if not 0 < lo < hi:
        raise InputError(f"ISO 8608 road: key 'n_range' must be (low, high) with 0 < low < high, got {n_range!r}")
    m = int(math.ceil((hi - lo) * length_m * oversample))
    m = max(m, 16)
    dn = (hi - lo) / m
    n = lo + dn * (np.arange(m) + 0.5)
    return n, np.sqrt(2.0 * psd(n, gd_n0, n0) * dn)


def white_noise_profile(gd_n0: float, length_m: float, dx_m: float, n00: float, rng: np.random.Generator,
                        n0: float = N0) -> tuple[np.ndarray, np.ndarray]:
    """One track of the filtered-white-noise method: x = 0, dx, ..., and z with z(0) = 0.

    Increment per step 2 pi n0 sqrt(G_d(n0)) sqrt(dx/2) N(0,1) (derivation in the module docstring)."""
    steps = int(math.floor(length_m / dx_m + 1e-9))
    if steps < 2:
        raise InputError(f"ISO 8608 road: length_m ({length_m}) must hold at least 2 steps of dx_m ({dx_m})")
    b = 2.0 * np.pi * n0 * math.sqrt(gd_n0)
    e = b * math.sqrt(dx_m / 2.0) * rng.standard_normal(steps)
    phi = math.exp(-2.0 * np.pi * n00 * dx_m)
    z = np.concatenate([[0.0], signal.lfilter([1.0], [1.0, -phi], e)])
    return dx_m * np.arange(steps + 1), z


def iso8608_road(iso_class: str = "C", *, length_m: float | None = None, seed: int | None = None,
                 method: str | None = None, correlation: float | None = None, gd_n0: float | None = None,
                 fade_in_m: float | None = None, n_range=None, n00: float | None = None,
                 dx_m: float | None = None, oversample: float | None = None, config_path=None) -> Road:
    """A two-track ISO 8608 road.

    ``iso_class`` A-H sets G_d(n0) to the class's geometric mean unless ``gd_n0`` (m^3) is given.
    Unset keywords take their values from ``data/roads/iso8608.toml``.  ``method`` is 'harmonic'
    (analytic :class:`HarmonicRoad`) or 'white-noise' (:class:`TabulatedRoad` at spacing dx_m).
    """
    cfg = config(config_path)
    letter = CLASS_LETTERS[_class_index(iso_class)]
    gd = class_mean(letter) if gd_n0 is None else check_positive(gd_n0, "gd_n0", "ISO 8608 road")
    length = check_positive(cfg["length_m"] if length_m is None else length_m, "length_m", "ISO 8608 road")
    seed = _check_seed(cfg["seed"] if seed is None else seed)
    method = cfg["method"] if method is None else method
    if method not in METHODS:
        raise InputError(f"ISO 8608 road: key 'method' must be one of {', '.join(METHODS)}, got {method!r}")
    rho = _check_corr(cfg["correlation"] if correlation is None else correlation)
    fade = check_positive(cfg["fade_in_m"] if fade_in_m is None else fade_in_m, "fade_in_m", "ISO 8608 road",
                          allow_zero=True)
    if fade > length:
        raise InputError(f"ISO 8608 road: fade_in_m ({fade}) must not exceed length_m ({length})")
    s_left, s_indep = np.random.SeedSequence(seed).spawn(2)
    rng_l, rng_2 = np.random.default_rng(s_left), np.random.default_rng(s_indep)
    mix = math.sqrt(max(0.0, 1.0 - rho * rho))
    name = f"iso8608:{letter}:seed={seed}"
    meta = {"iso_class": letter, "gd_n0_m3": gd, "seed": seed, "method": method, "correlation": rho,
            "fade_in_m": fade}
    if method == "harmonic":
        nr = cfg["n_range"] if n_range is None else tuple(n_range)
        if len(nr) != 2:
            raise InputError(f"ISO 8608 road: key 'n_range' must be (low, high), got {n_range!r}")
        nr = (check_positive(nr[0], "n_range[0]", "ISO 8608 road"), check_positive(nr[1], "n_range[1]", "ISO 8608 road"))
        ovs = check_positive(cfg["oversample"] if oversample is None else oversample, "oversample", "ISO 8608 road")
        n, amp = harmonic_amplitudes(gd, length, nr, ovs)
        c_l = amp * np.exp(1j * rng_l.uniform(0.0, 2.0 * np.pi, n.size))
        c_2 = amp * np.exp(1j * rng_2.uniform(0.0, 2.0 * np.pi, n.size))
        meta.update(n_range_cycles_per_m=nr, n_harmonics=int(n.size))
        desc = (f"ISO 8608 class {letter} (G_d(n0) = {gd * 1e6:g}e-6 m^3), harmonic superposition of "
                f"{n.size} cosines over {nr[0]:g}-{nr[1]:g} cycles/m, seed {seed}, left/right correlation {rho:g}")
        return HarmonicRoad(n, c_l, rho * c_l + mix * c_2, length, name=name, fade_in_m=fade,
                            description=desc, meta=meta)
    nn = check_positive(cfg["n00"] if n00 is None else n00, "n00", "ISO 8608 road")
    dx = check_positive(cfg["dx_m"] if dx_m is None else dx_m, "dx_m", "ISO 8608 road")
    x, z_l = white_noise_profile(gd, length, dx, nn, rng_l)
    _, z_2 = white_noise_profile(gd, length, dx, nn, rng_2)
    z_r = rho * z_l + mix * z_2
    if fade:
        u = np.clip(x / fade, 0.0, 1.0)
        w = 0.5 * (1.0 - np.cos(np.pi * u))
        z_l, z_r = w * z_l, w * z_r
    meta.update(n00_cycles_per_m=nn, dx_m=dx)
    desc = (f"ISO 8608 class {letter} (G_d(n0) = {gd * 1e6:g}e-6 m^3), filtered white noise "
            f"(n00 = {nn:g} cycles/m, dx = {dx:g} m), seed {seed}, left/right correlation {rho:g}")
    return TabulatedRoad(x, z_l, z_r, name=name, description=desc, meta=meta, source=name)


# ------------------------------------------------------------------ estimation
def _uniform_dx(x: np.ndarray, where: str) -> float:
    if x.ndim != 1 or x.size < 16:
        raise InputError(f"{where}: x must be 1-D with at least 16 samples, got shape {x.shape}")
    d = np.diff(x)
    dx = float(d.mean())
    if not dx > 0 or not np.allclose(d, dx, rtol=1e-6, atol=1e-12):
        raise InputError(f"{where}: x must be uniformly spaced and increasing (use Road.sampled(dx))")
    return dx


def level_spectrum(x, z, segment_m: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Welch one-sided PSD (n in cycles/m, P in m^3): Hann, 50 % overlap, linear detrend."""
    x, z = as_x_array(x), as_x_array(z)
    dx = _uniform_dx(x, "estimate_class")
    if z.shape != x.shape:
        raise InputError(f"estimate_class: z must have the shape of x {x.shape}, got {z.shape}")
    seg = config()["segment_m"] if segment_m is None else check_positive(segment_m, "segment_m", "estimate_class")
    nper = min(x.size, max(16, int(round(seg / dx))))
    return signal.welch(z, fs=1.0 / dx, window="hann", nperseg=nper, noverlap=nper // 2,
                        detrend="linear", scaling="density")


def estimate_level(x, z, band=None, segment_m: float | None = None) -> float:
    """G_d(n0) estimate in m^3: linear-domain mean of P(n) (n/n0)^2 over ``band`` (cycles/m)."""
    band = config()["band"] if band is None else band
    try:
        lo, hi = float(band[0]), float(band[1])
    except (TypeError, ValueError, IndexError):
        raise InputError(f"estimate_class: key 'band' must be (low, high) in cycles/m, got {band!r}") from None
    if not 0 < lo < hi:
        raise InputError(f"estimate_class: key 'band' must satisfy 0 < low < high, got {band!r}")
    n, p = level_spectrum(x, z, segment_m)
    m = (n >= lo) & (n <= hi)
    if m.sum() < 5:
        raise InputError(f"estimate_class: only {int(m.sum())} Welch bins in band {lo:g}-{hi:g} cycles/m; "
                         f"expected >= 5 (longer profile, longer segment_m or a wider band)")
    if hi > n[-1] * (1 + 1e-9):
        raise InputError(f"estimate_class: band upper limit {hi:g} cycles/m exceeds the Nyquist frequency "
                         f"{n[-1]:g} cycles/m of the samples")
    return float(np.mean(p[m] * (n[m] / N0) ** 2))


def estimate_class(x, z, band=None, segment_m: float | None = None) -> tuple[str, float]:
    """(class letter, G_d(n0) estimate in m^3) of a uniformly sampled profile z(x).

    Default band 0.05-1.0 cycles/m and Welch segments of 200 m (``data/roads/iso8608.toml``)."""
    g = estimate_level(x, z, band, segment_m)
    if not g > 0:
        raise InputError("estimate_class: the profile has no power in the band (flat road?)")
    return classify(g), g
