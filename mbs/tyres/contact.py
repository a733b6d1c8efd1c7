"""Tyre-road contact geometry in numpy: the radial-spring reference and the effective road profile.

Plane of the wheel: x forward along the track, z up; the wheel centre is at (xc, zc), the unloaded
radius is R; a road is a polyline (road_x, road_z), level (held) beyond its ends like
:class:`mbs.roads.base.Road`.

Radial-spring (multi-point) contact, the REFERENCE
    N rays from the wheel centre at angles theta_i from straight down (positive forward), spaced
    d_theta over +-theta_max.  Ray i has the deflection d_i = max(0, R - s_i), s_i the distance from
    the centre to the first point of the road along the ray (exact intersection with the polyline).
    Each ray carries a radial spring of force f(d_i) d_theta pointing from the road to the centre; the
    resultant is F_z = sum f cos(theta), F_x = -sum f sin(theta) (an obstacle ahead pushes back).
    The spring law f(d) [N/rad] is CALIBRATED so that on flat ground the resultant reproduces the tyre's
    vertical curve F(d) from its property file (an Abel-type equation, solved by marching,
    :func:`calibrate_radial_springs`).  The radial springs do not interact (no belt bending), the
    classical model of Davis (1974) / Captain et al. (1979).

Effective road profile (what the solver uses)
    For a set of deflection levels d_1 < ... < d_K (fractions of the static deflection), the reference
    tyre is rolled quasi-statically over the road at the constant vertical load F(d_k) of each level:
    its centre height zc_k(x) gives the level's effective height w_k(x) = zc_k(x) - (R - d_k) and its
    force direction the effective slope beta_k(x) = -F_x/F_z.  On flat or uniformly inclined road
    w_k = z and beta_k = dz/dx for every k.  A single radial spring then evaluates, for a wheel centre at
    (x, zc), the deflection d_eq piecewise linearly in zc through the points (zc_k(x), d_k) (slope -1
    beyond the first and last level), the vertical force F(d_eq) from the property curve and the
    longitudinal force -beta_eq F.  Quasi-static rolling at any level's load reproduces the reference
    (up to the linear interpolation of the profile between its x points); between levels it interpolates
    (accuracy in docs/tyres.md: within 3.5 % of the static load on 5-10 cm steps and the paper's bumps).
    This is the role of Schmeitz's tandem cams in MF-Swift, with the basic function taken from the
    radial-spring reference instead of a fitted ellipse.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mbs.errors import InputError


# --------------------------------------------------------------------------------------------- helpers
def _road(road_x, road_z):
    x = np.asarray(road_x, float)
    z = np.asarray(road_z, float)
    if x.ndim != 1 or x.shape != z.shape or x.size < 2:
        raise InputError(f"road polyline: need two 1-D arrays of equal length >= 2, got {x.shape} and {z.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
        raise InputError("road polyline: NaN or infinite value")
    if np.any(np.diff(x) <= 0):
        raise InputError("road polyline: x must increase strictly")
    return x, z


def road_table(road, side: str = "left", dx_m: float = 0.005, x_range=None):
    """(x, z) polyline of a :class:`mbs.roads.base.Road` (or pass-through of an (x, z) pair)."""
    if isinstance(road, (tuple, list)) and len(road) == 2:
        return _road(*road)
    lo, hi = (None, None) if x_range is None else x_range
    x, zl, zr = road.to_table(dx_m, lo, hi)
    return _road(x, zl if side == "left" else zr)


def _kinks(x, z, tol=1e-12):
    """x of interior polyline nodes where the slope changes."""
    s = np.diff(z) / np.diff(x)
    scale = max(1.0, float(np.max(np.abs(s))))
    return x[1:-1][np.abs(np.diff(s)) > tol * scale]


# ------------------------------------------------------------------------------ radial-spring reference
def calibrate_radial_springs(radius_m, deflection_m, force_N, nodes: int = 80, quadrature: int = 4000):
    """Radial spring law f(d) [N/rad] whose flat-ground resultant equals the curve F(d).

    On flat ground at vertical deflection D the ray at angle theta is compressed by
    d(theta) = R - (R - D)/cos(theta) for |theta| < acos((R - D)/R), and
    F(D) = integral f(d(theta)) cos(theta) dtheta.  With f piecewise linear on nodes d_m (denser near 0,
    where f grows like sqrt(d)) the equations for D = d_1, d_2, ... form a lower-triangular system,
    solved row by row.  Returns (d_m, f_m)."""
    R = float(radius_m)
    dmax = float(np.max(deflection_m))
    dm = dmax * (np.arange(nodes + 1) / nodes) ** 2
    Fm = np.interp(dm, deflection_m, force_N)
    A = np.zeros((nodes + 1, nodes + 1))
    u = (np.arange(quadrature) + 0.5) / quadrature
    for j in range(1, nodes + 1):
        th0 = math.acos((R - dm[j]) / R)
        th = th0 * (1.0 - (1.0 - u) ** 2)         # clustered towards the contact edge (d -> 0)
        w = th0 * 2.0 * (1.0 - u) / quadrature
        d = np.clip(R - (R - dm[j]) / np.cos(th), 0.0, None)
        idx = np.clip(np.searchsorted(dm, d, side="right") - 1, 0, nodes - 1)
        t = (d - dm[idx]) / (dm[idx + 1] - dm[idx])
        c = 2.0 * np.cos(th) * w                   # both sides of the contact
        np.add.at(A[j], idx, c * (1.0 - t))
        np.add.at(A[j], idx + 1, c * t)
    f = np.zeros(nodes + 1)
    for j in range(1, nodes + 1):
        f[j] = (Fm[j] - A[j, :j] @ f[:j]) / A[j, j]
    return dm, f


@dataclass
class ContactResult:
    """Resultant of a contact evaluation (forces on the wheel, N; positions in m)."""

    Fz: float
    Fx: float
    patch_x: float          # contact patch centre (force-weighted mean of the contact points)
    patch_z: float
    deflection: np.ndarray  # per ray (reference) or the single equivalent deflection (effective)


class RadialSpringReference:
    """The multi-point radial-spring tyre (see the module docstring)."""

    def __init__(self, radius_m, deflection_m, force_N, ray_count: int = 321, half_angle_deg: float = 80.0):
        if ray_count < 3:
            raise InputError(f"radial-spring contact: ray_count must be >= 3, got {ray_count}")
        if not 0 < half_angle_deg < 90:
            raise InputError(f"radial-spring contact: half angle must be in (0, 90) deg, got {half_angle_deg}")
        self.R = float(radius_m)
        self.curve_d = np.asarray(deflection_m, float)
        self.curve_F = np.asarray(force_N, float)
        self.spring_d, self.spring_f = calibrate_radial_springs(self.R, self.curve_d, self.curve_F)
        self._spring_slope = np.diff(self.spring_f) / np.diff(self.spring_d)
        M = len(self.spring_d) - 1     # the calibration's nodes are quadratically spaced: no search needed
        self._quadratic_nodes = np.allclose(self.spring_d, self.spring_d[-1] * (np.arange(M + 1) / M) ** 2,
                                            rtol=1e-12, atol=0.0)
        tm = math.radians(half_angle_deg)
        self.theta = np.linspace(-tm, tm, int(ray_count))
        self.dtheta = float(self.theta[1] - self.theta[0])
        self.sin, self.cos = np.sin(self.theta), np.cos(self.theta)
        # flat-ground force of the discrete rays (differs from the curve by the ray discretisation)
        self._flat_d = np.linspace(0.0, min(0.95 * self.R, 3.0 * self.curve_d[-1]), 2001)
        self._flat_F = np.array([self._sum(np.maximum(self.R - (self.R - D) / self.cos, 0.0))[0]
                                 for D in self._flat_d])

    # ------------------------------------------------------------------ spring law and resultants
    def spring(self, d):
        """f(d) in N/rad, linear beyond the calibrated range, 0 for d <= 0."""
        d = np.asarray(d, float)
        dm, fm = self.spring_d, self.spring_f
        f = np.interp(d, dm, fm)
        s = (fm[-1] - fm[-2]) / (dm[-1] - dm[-2])
        f = np.where(d > dm[-1], fm[-1] + s * (d - dm[-1]), f)
        return np.where(d > 0.0, f, 0.0)

    def _sum(self, d):
        f = self.spring(d) * self.dtheta
        return float(f @ self.cos), float(-(f @ self.sin)), f

    def flat_force(self, deflection_m):
        """Vertical force of the discrete rays on flat ground at a vertical deflection (N)."""
        return np.interp(deflection_m, self._flat_d, self._flat_F)

    def flat_deflection(self, load_N):
        """Inverse of :meth:`flat_force`."""
        return np.interp(load_N, self._flat_F, self._flat_d)

    # ----------------------------------------------------------------------- exact ray intersection
    def ray_lengths(self, xc, zc, road_x, road_z):
        """Distance from (xc, zc) to the first road point along every ray (R where the ray misses).

        The road is a polyline; along a ray g(s) = z_road(xc + s sin) - (zc - s cos) is linear between
        the parameters s at which the ray passes road nodes, so evaluating g at s = 0, at those nodes and
        at s = R and interpolating linearly at the first sign change is exact."""
        R, sn, cs = self.R, self.sin, self.cos
        win = (road_x > xc - R) & (road_x < xc + R)
        xw = road_x[win]
        with np.errstate(divide="ignore", invalid="ignore"):
            S = (xw[None, :] - xc) / sn[:, None]
        S = np.where((S > 0) & (S < R), S, R)
        n = len(sn)
        S = np.concatenate([np.zeros((n, 1)), S, np.full((n, 1), R)], axis=1)
        S.sort(axis=1)
        G = np.interp(xc + S * sn[:, None], road_x, road_z) - zc + S * cs[:, None]
        pos = G >= 0.0
        hit = pos.any(axis=1)
        k = np.maximum(np.argmax(pos, axis=1), 1)
        i = np.arange(n)
        g0, g1, s0, s1 = G[i, k - 1], G[i, k], S[i, k - 1], S[i, k]
        den = np.where(g1 > g0, g1 - g0, 1.0)
        s = np.where(hit, s0 + (s1 - s0) * (-g0) / den, R)
        return np.where(G[:, 0] >= 0.0, 0.0, s)   # centre at or below the road

    def contact(self, xc, zc, road_x, road_z) -> ContactResult:
        road_x, road_z = _road(road_x, road_z)
        s = self.ray_lengths(float(xc), float(zc), road_x, road_z)
        d = np.maximum(self.R - s, 0.0)
        Fz, Fx, f = self._sum(d)
        px, pz = xc + s * self.sin, zc - s * self.cos
        w = f if f.sum() > 0 else np.ones_like(f)
        return ContactResult(Fz, Fx, float(px @ w / w.sum()), float(pz @ w / w.sum()), d)

    def forces(self, xc, zc, road_x, road_z):
        """(Fz, Fx) arrays for centre positions xc, zc (broadcast)."""
        road_x, road_z = _road(road_x, road_z)
        xc, zc = np.broadcast_arrays(np.asarray(xc, float), np.asarray(zc, float))
        out = np.array([self._sum(np.maximum(self.R - self.ray_lengths(a, b, road_x, road_z), 0.0))[:2]
                        for a, b in zip(xc.ravel(), zc.ravel())])
        return out[:, 0].reshape(xc.shape), out[:, 1].reshape(xc.shape)

    def quasi_static(self, xs, load_N, road_x, road_z, tol_m: float = 1e-8):
        """Centre height zc(x) and F_x(x) of the tyre rolled at the constant vertical load ``load_N``."""
        from scipy.optimize import brentq
        road_x, road_z = _road(road_x, road_z)
        D = float(self.flat_deflection(load_N))
        zc, Fx = [], []
        for x in np.atleast_1d(np.asarray(xs, float)):
            win = np.concatenate([road_z[(road_x > x - self.R) & (road_x < x + self.R)],
                                  np.interp([x - self.R, x + self.R], road_x, road_z)])
            lo, hi = win.min() + self.R - D - 1e-3, win.max() + self.R - D + 1e-3
            fun = lambda z: self._sum(np.maximum(self.R - self.ray_lengths(x, z, road_x, road_z), 0.0))[0] - load_N
            z = brentq(fun, lo, hi, xtol=tol_m)
            zc.append(z)
            Fx.append(self._sum(np.maximum(self.R - self.ray_lengths(x, z, road_x, road_z), 0.0))[1])
        return np.array(zc), np.array(Fx)

    # ------------------------------------------------- fast level solver (sampled rays) for profiles
    def _fan(self, xc, road_x, road_z, rays, forward: bool):
        """Precomputed first-hit search for the forward (theta > 0) or backward rays ``rays`` of the
        wheel centres ``xc`` (one chunk).

        Along a ray with angle theta the road point at abscissa x is hit when
        q(x) = z(x) + |x - xc| cot|theta| >= zc, and q is linear between the road's nodes.  On a common
        grid made of the road nodes ahead of (behind) the centres and the centres themselves, the
        running maximum Q of q gives the first hit for ANY centre height exactly (polyline roads)."""
        R = self.R
        sn = np.abs(self.sin[rays])
        ct = self.cos[rays] / sn
        reach = R * float(sn.max()) if len(rays) else 0.0
        if forward:
            lo, hi = xc.min(), xc.max() + reach
            nodes = road_x[(road_x > lo) & (road_x < hi)]
            G = np.unique(np.concatenate([nodes, xc, [hi]]))
            rel = G[None, :] - xc[:, None]                       # (C, G) distance ahead
        else:
            lo, hi = xc.min() - reach, xc.max()
            nodes = road_x[(road_x > lo) & (road_x < hi)]
            G = np.unique(np.concatenate([nodes, xc, [lo]]))[::-1]
            rel = xc[:, None] - G[None, :]                       # distance behind
        zG = np.interp(G, road_x, road_z)
        q = zG[None, None, :] + rel[:, None, :] * ct[None, :, None]     # (C, nr, G)
        valid = np.broadcast_to(rel[:, None, :] >= 0.0, q.shape)
        fill = float(q[valid].min()) - 1.0
        q = np.where(valid, q, fill)
        Q = np.maximum.accumulate(q, axis=2)
        C, nr, nG = q.shape
        span = float(Q.max()) - fill + 1.0
        off = (np.arange(C * nr).reshape(C, nr) * span)[:, :, None]
        base = np.arange(C * nr).reshape(C, nr) * nG
        return dict(G=G, rel=rel, relflat=rel.ravel(), q=q.ravel(), Qflat=(Q + off).ravel(), off=off,
                    off2=off[:, :, 0], sn=sn, nG=nG, C=C, nr=nr, base=base[:, :, None], base2=base)

    def _fan_hits(self, fan, cp, zc):
        """Ray lengths s (P, nr) of a precomputed fan for P centre heights zc (P,) at the chunk's
        positions cp (P,) (inf: no hit), and ds/dzc: between grid points the hit slides along a straight
        piece of road (0 where the centre or a grid point is hit)."""
        nG, nr = fan["nG"], fan["nr"]
        base = fan["base2"][cp]                                   # (P, nr) row starts in Qflat
        j = np.searchsorted(fan["Qflat"], (zc[:, None] + fan["off2"][cp]).ravel(), side="left")
        j = j.reshape(len(cp), nr) - base
        miss = j >= nG
        jc = np.clip(j, 1, nG - 1)
        jj = jc + base
        q0, q1 = fan["q"][jj - 1], fan["q"][jj]
        rb = (cp * nG)[:, None] + jc                              # into rel (C, nG) flattened
        r0, r1 = fan["relflat"][rb - 1], fan["relflat"][rb]
        rise = q1 - q0
        den = np.where(rise > 0.0, rise, 1.0)
        t = (zc[:, None] - q0) / den
        slides = (t > 0.0) & (t < 1.0) & (rise > 0.0) & (r0 >= 0.0) & (j > 0) & ~miss
        dist = np.where(r0 < 0.0, 0.0, r0 + (r1 - r0) * np.clip(t, 0.0, 1.0))   # first grid point: the centre
        dist = np.where(j <= 0, 0.0, dist)
        sn = fan["sn"][None, :]
        s = np.where(miss, np.inf, dist / sn)
        return s, np.where(slides, (r1 - r0) / den, 0.0) / sn

    def _spring_and_rate(self, d):
        """:meth:`spring` and its slope df/dd (0 for d <= 0), with the segment found from the nodes'
        quadratic spacing d_m = d_max (m / M)^2 instead of a search."""
        dm, fm = self.spring_d, self.spring_f
        M = len(dm) - 1
        if self._quadratic_nodes:
            i = np.clip((M * np.sqrt(np.maximum(d, 0.0) / dm[-1])).astype(np.intp), 0, M - 1)
            # rounding at a node: one segment either way
            i = np.clip(i - (d < dm[i]) + (d >= dm[np.minimum(i + 1, M)]) * (i < M - 1), 0, M - 1)
        else:
            i = np.clip(np.searchsorted(dm, d, side="right") - 1, 0, M - 1)
        k = self._spring_slope[i]
        pos = d > 0.0
        return np.where(pos, fm[i] + k * (d - dm[i]), 0.0), np.where(pos, k, 0.0)

    def level_heights(self, xs, deflections_m, road_x, road_z, chunk: int = 16, tol_m: float = 1e-6):
        """Centre heights zc[k, i] at which the tyre at xs[i] carries the flat-ground load of level k,
        and the force direction slopes beta[k, i] = -F_x/F_z there (polyline roads: exact up to tol_m).

        The ray hits come from :meth:`_fan` (one search per centre height).  Each height is solved by
        Newton's method on F_z(zc) = F_k with the exact derivative (spring slopes times the rate at which
        each ray's hit slides along the road), safeguarded by a bracket: [z_min, z_max] + R - d_k over
        the window |x - xc| < R holds the solution (a road everywhere above z_min deflects every ray at
        least as much as flat ground at z_min), the force falls monotonically with zc, so every
        evaluation narrows the bracket, and a Newton step that leaves it or does not halve the last
        step is replaced by regula falsi (bisection while an end is not evaluated, and after a step that
        was not Newton's, so the bracket at least halves every two such steps).  A height is done
        when its Newton step is below tol_m / 4 (quadratic convergence: its error is then well below
        that); only the heights not yet done are evaluated again.  First guess: the previous chunk's
        last two solutions extrapolated."""
        road_x, road_z = _road(road_x, road_z)
        xs = np.asarray(xs, float)
        Dk = np.asarray(deflections_m, float)
        Fk = self.flat_force(Dk)
        R = self.R
        K, n = len(Dk), len(xs)
        zc_out = np.empty((K, n))
        beta_out = np.empty((K, n))
        self.evaluations = 0                  # heights evaluated (benchmarks)
        # window extremes per position: nodes inside |x' - x| < R and the polyline at the window ends
        ends = np.interp(np.concatenate([xs - R, xs + R]), road_x, road_z).reshape(2, n)
        zmin, zmax = ends.min(axis=0), ends.max(axis=0)
        i0 = np.searchsorted(road_x, xs - R, side="right")
        i1 = np.searchsorted(road_x, xs + R, side="left")
        has = i1 > i0
        if np.any(has):
            idx = np.stack([i0[has], i1[has]], axis=1).ravel()
            zpad = np.append(road_z, road_z[-1])
            zmin[has] = np.minimum(zmin[has], np.minimum.reduceat(zpad, idx)[0::2])
            zmax[has] = np.maximum(zmax[has], np.maximum.reduceat(zpad, idx)[0::2])
        xp = zp = None                        # previous chunk's last two positions and solutions
        for c0 in range(0, n, chunk):
            sl = slice(c0, min(n, c0 + chunk))
            x = xs[sl]
            C = len(x)
            dz = float(np.max(zmax[sl] - zmin[sl]))
            # rays that can touch any level of any position in the chunk: cos(theta) >= (R - d_K - dz)/R
            cos_min = max(0.0, R - Dk[-1] - dz) / R
            usable = self.cos >= cos_min - 1e-12
            fwd = np.flatnonzero(usable & (self.sin > 1e-12))
            bwd = np.flatnonzero(usable & (self.sin < -1e-12))
            vert = np.flatnonzero(usable & (np.abs(self.sin) <= 1e-12))
            fans = [(self._fan(x, road_x, road_z, r, f), r) for r, f in ((fwd, True), (bwd, False)) if len(r)]
            z_at = np.interp(x, road_x, road_z)
            # the C*K heights as flat arrays: position index cp, level index kp
            cp, kp = np.divmod(np.arange(C * K), K)
            F_target = Fk[kp]

            def resultant(a, zc):
                """F_z, F_x and dF_z/dzc of the heights with flat indices a at centre heights zc."""
                self.evaluations += len(a)
                Fz = np.zeros(len(a))
                Fx = np.zeros(len(a))
                dF = np.zeros(len(a))
                for fan, r in fans:
                    s, ds = self._fan_hits(fan, cp[a], zc)
                    f, fd = self._spring_and_rate(R - s)
                    Fz += f @ (self.cos[r] * self.dtheta)
                    Fx -= f @ (self.sin[r] * self.dtheta)
                    dF -= (fd * ds) @ (self.cos[r] * self.dtheta)
                for _ in vert:
                    f, fd = self._spring_and_rate(R - np.maximum(zc - z_at[cp[a]], 0.0))
                    Fz += f * self.dtheta
                    dF -= fd * (zc > z_at[cp[a]]) * self.dtheta
                return Fz, Fx, dF

            lo = (zmin[sl][:, None] + R - Dk[None, :]).ravel()      # F >= Fk here
            hi = (zmax[sl][:, None] + R - Dk[None, :]).ravel()      # F <= Fk here
            if zp is None:
                guess = z_at[:, None] + R - Dk[None, :]            # flat road under the centre
            elif xp[1] > xp[0]:
                guess = zp[1] + (zp[1] - zp[0]) * ((x - xp[1]) / (xp[1] - xp[0]))[:, None]
            else:
                guess = np.broadcast_to(zp[1], (C, K))
            z = np.clip(guess.ravel(), lo, hi)
            glo = np.full(C * K, np.nan)           # residuals at the bracket ends (nan: not evaluated)
            ghi = np.full(C * K, np.nan)
            last = np.full(C * K, np.inf)
            fell = np.zeros(C * K, bool)           # the last step was not Newton's
            zf, Fzf, Fxf = np.empty(C * K), np.empty(C * K), np.empty(C * K)
            a = np.arange(C * K)                   # heights not done
            for _ in range(100):
                Fz, Fx, dF = resultant(a, z[a])
                za = z[a]
                g = Fz - F_target[a]
                up, down = g >= 0.0, g <= 0.0
                lo[a], glo[a] = np.where(up, za, lo[a]), np.where(up, g, glo[a])
                hi[a], ghi[a] = np.where(down, za, hi[a]), np.where(down, g, ghi[a])
                newton = za - g / np.where(dF < 0.0, dF, -1.0)
                step = np.abs(newton - za)
                good = (dF < 0.0) & (newton >= lo[a]) & (newton <= hi[a]) & (step <= 0.5 * last[a])
                # regula falsi can keep one end for many steps: after a fallback step the next is bisection
                den = glo[a] - ghi[a]
                known = np.isfinite(den) & (den > 0.0) & ~fell[a]
                lam = np.clip(np.where(known, glo[a] / np.where(known, den, 1.0), 0.5), 0.05, 0.95)
                z_new = np.where(good, newton, lo[a] + lam * (hi[a] - lo[a]))
                fell[a] = ~good
                fin = (good & (step < 0.25 * tol_m)) | (hi[a] - lo[a] < 0.25 * tol_m)
                f_idx = a[fin]
                zf[f_idx], Fzf[f_idx], Fxf[f_idx] = za[fin], Fz[fin], Fx[fin]
                last[a] = np.abs(z_new - za)
                z[a] = z_new
                a = a[~fin]
                if a.size == 0:
                    break
            else:
                raise RuntimeError("level_heights: no convergence in 100 iterations")
            zf, Fzf, Fxf = zf.reshape(C, K), Fzf.reshape(C, K), Fxf.reshape(C, K)
            if C >= 2:
                xp, zp = x[-2:], zf[-2:]
            zc_out[:, sl] = zf.T
            beta_out[:, sl] = (-Fxf / np.where(Fzf > 0, Fzf, 1.0)).T
        return zc_out, beta_out


# ---------------------------------------------------------------------------- effective road profile
@dataclass
class EffectiveProfile:
    """Effective heights w[k] and slopes beta[k] of K deflection levels on a common x grid.

    ``height_rate[k]`` = dw_k/dx (for the deflection rate).  Beyond the grid the profile is level at
    its end values.  :meth:`evaluate` is the numpy twin of the compiled force element's geometry.
    """

    x: np.ndarray
    levels_m: np.ndarray
    height: np.ndarray
    slope: np.ndarray
    height_rate: np.ndarray
    radius_m: float
    description: str = ""

    def __post_init__(self):
        K = len(self.levels_m)
        for name in ("height", "slope", "height_rate"):
            a = np.atleast_2d(np.asarray(getattr(self, name), float))
            if a.shape != (K, len(self.x)):
                raise ValueError(f"EffectiveProfile.{name}: shape {a.shape}, expected {(K, len(self.x))}")
            setattr(self, name, a)

    def save(self, path) -> None:
        """Write the profile to a ``.npz`` file (profiles of long rough roads take a while to compute)."""
        import os
        import tempfile
        from pathlib import Path
        path = Path(path)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".npz", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, x=self.x, levels_m=self.levels_m, height=self.height, slope=self.slope,
                         height_rate=self.height_rate, radius_m=self.radius_m, description=self.description)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    @classmethod
    def load(cls, path) -> "EffectiveProfile":
        try:
            with np.load(path) as f:
                return cls(f["x"], f["levels_m"], f["height"], f["slope"], f["height_rate"],
                           float(f["radius_m"]), str(f["description"]))
        except (OSError, KeyError, ValueError) as exc:
            raise InputError(f"{path}: not an effective-profile file ({exc})") from None

    def centre_heights(self, x):
        """zc_k(x) = w_k(x) + R - d_k, (K, len(x))."""
        x = np.atleast_1d(np.asarray(x, float))
        w = np.array([np.interp(x, self.x, hk) for hk in self.height])
        return w + self.radius_m - self.levels_m[:, None]

    def evaluate(self, x, zc):
        """Equivalent deflection d_eq, slope beta_eq and dw/dx at wheel centres (x, zc) (arrays)."""
        x = np.atleast_1d(np.asarray(x, float))
        zc = np.broadcast_to(np.atleast_1d(np.asarray(zc, float)), x.shape)
        zk = self.centre_heights(x)
        bk = np.array([np.interp(x, self.x, b) for b in self.slope])
        rk = np.array([np.interp(x, self.x, r) for r in self.height_rate])
        D = self.levels_m
        K = len(D)
        if K == 1:
            return D[0] + zk[0] - zc, bk[0], rk[0]
        # per sample the segment k with zk[k] > zc >= zk[k + 1] (the last level above the centre); above
        # the first level and below the last one the end levels continue. Vectorised over the samples:
        # the same operations on the same numbers as one sample at a time, so the same bits.
        cols = np.arange(x.size)
        above = zk > zc[None, :]
        k = np.where(above.any(axis=0), K - 1 - np.argmax(above[::-1], axis=0), 0)
        k = np.minimum(k, K - 2)
        zk0, zk1 = zk[k, cols], zk[k + 1, cols]
        lam = (zk0 - zc) / (zk0 - zk1)
        d = D[k] + lam * (D[k + 1] - D[k])
        beta = bk[k, cols] + lam * (bk[k + 1, cols] - bk[k, cols])
        rate = rk[k, cols] + lam * (rk[k + 1, cols] - rk[k, cols])
        top, bottom = zc >= zk[0], zc <= zk[-1]
        d = np.where(top, D[0] + zk[0] - zc, np.where(bottom, D[-1] + zk[-1] - zc, d))
        beta = np.where(top, bk[0], np.where(bottom, bk[-1], beta))
        rate = np.where(top, rk[0], np.where(bottom, rk[-1], rate))
        return d, beta, rate

    def contact(self, x, zc, vertical_force) -> ContactResult:
        """Single-spring resultant at one centre position; ``vertical_force(d)`` is the tyre's curve."""
        d, beta, _ = self.evaluate([x], [zc])
        Fz = float(vertical_force(d)[0]) if d[0] > 0 else 0.0
        # the force acts through the wheel centre, normal to the effective surface: the patch centre is
        # where that line meets the deflected tyre, at R - d from the centre
        nb = math.hypot(1.0, float(beta[0]))
        r = self.radius_m - float(d[0])
        return ContactResult(Fz, -float(beta[0]) * Fz, x + r * float(beta[0]) / nb, zc - r / nb, d)


def _finish(x, zc, beta, levels, R, description):
    w = zc - (R - levels[:, None])
    rate = np.array([np.gradient(wk, x) for wk in w])
    return EffectiveProfile(x, levels, w, beta, rate, R, description)


def effective_profile(reference: RadialSpringReference, road_x, road_z, levels_m, *, x_range=None,
                      step_m: float = 0.005) -> EffectiveProfile:
    """The effective road profile of ``reference`` over the polyline road (see the module docstring).

    Where the road within +-R of x is one straight segment the levels are analytic (the flat-ground
    solution turned by the road angle); near every kink of the polyline they are solved numerically at
    ``step_m`` spacing.  ``x_range`` (default: the polyline's range) is the span the wheel will visit.
    """
    road_x, road_z = _road(road_x, road_z)
    levels = np.asarray(levels_m, float)
    if levels.ndim != 1 or len(levels) < 1 or np.any(np.diff(levels) <= 0) or levels[0] <= 0:
        raise InputError(f"effective profile: levels must be increasing deflections > 0 m, got {levels_m!r}")
    R = reference.R
    lo, hi = (road_x[0], road_x[-1]) if x_range is None else (float(x_range[0]), float(x_range[1]))
    if not hi > lo:
        raise InputError(f"effective profile: x_range must be (low, high) with high > low, got {x_range!r}")
    kinks = _kinks(road_x, road_z)
    # zones within R of a kink (and of a sloped polyline end, where the held level road starts)
    ends = [road_x[0]] if road_z[1] != road_z[0] else []
    ends += [road_x[-1]] if road_z[-1] != road_z[-2] else []
    centres = np.concatenate([kinks, ends])
    centres = centres[(centres > lo - R) & (centres < hi + R)]
    zones = []
    for c in np.sort(centres):
        a, b = max(lo, c - R), min(hi, c + R)
        if b <= a:
            continue
        if zones and a <= zones[-1][1]:
            zones[-1][1] = max(zones[-1][1], b)
        else:
            zones.append([a, b])
    xs_num = [np.linspace(a, b, max(2, int(math.ceil((b - a) / step_m)) + 1)) for a, b in zones]
    xs_num = np.concatenate(xs_num) if xs_num else np.empty(0)
    # analytic points: range ends and the zone edges' outer neighbours (straight in between)
    gaps = []
    edges = [lo] + [v for z in zones for v in z] + [hi]
    for a, b in zip(edges[0::2], edges[1::2]):
        if b > a:
            gaps.append((a, b))
    xs_an = np.array(sorted({v for a, b in gaps for v in (a, b)} - set(xs_num.tolist()))) if gaps else np.empty(0)
    zc_num, beta_num = (reference.level_heights(xs_num, levels, road_x, road_z)
                        if xs_num.size else (np.empty((len(levels), 0)),) * 2)
    zc_an, beta_an = _planar_levels(reference, xs_an, levels, road_x, road_z)
    x = np.concatenate([xs_num, xs_an])
    order = np.argsort(x, kind="stable")
    x = x[order]
    zc = np.concatenate([zc_num, zc_an], axis=1)[:, order]
    beta = np.concatenate([beta_num, beta_an], axis=1)[:, order]
    keep = np.concatenate([[True], np.diff(x) > 1e-9])
    return _finish(x[keep], zc[:, keep], beta[:, keep], levels, R,
                   f"radial-spring effective profile, {len(levels)} levels, {keep.sum()} points")


def _planar_levels(reference, xs, levels, road_x, road_z):
    """Level heights where the road within +-R is one straight segment of slope s = tan(alpha)."""
    R = reference.R
    z = np.interp(xs, road_x, road_z)
    # slope of the segment under x (0 beyond the polyline, where the road is level)
    i = np.clip(np.searchsorted(road_x, xs, side="right") - 1, 0, len(road_x) - 2)
    s = (road_z[i + 1] - road_z[i]) / (road_x[i + 1] - road_x[i])
    s = np.where((xs < road_x[0]) | (xs >= road_x[-1]), 0.0, s)
    ca = 1.0 / np.sqrt(1.0 + s ** 2)
    Fk = reference.flat_force(levels)
    # normal force Fk / cos(alpha) at the normal deflection dn; centre (R - dn)/cos(alpha) above the road
    dn = reference.flat_deflection(Fk[:, None] / ca[None, :])
    zc = z[None, :] + (R - dn) / ca[None, :]
    return zc, np.broadcast_to(s, zc.shape).copy()


def point_follower_profile(road_x, road_z, radius_m, x_range=None) -> EffectiveProfile:
    """The single point follower: one level whose effective height and slope are the road's own."""
    road_x, road_z = _road(road_x, road_z)
    lo, hi = (road_x[0], road_x[-1]) if x_range is None else x_range
    nodes = road_x[(road_x > lo) & (road_x < hi)]
    eps = 1e-9 * max(1.0, float(np.max(np.abs(road_x))))
    x = np.unique(np.concatenate([[lo, hi], nodes, nodes - eps]))
    z = np.interp(x, road_x, road_z)
    # slope piecewise constant per road segment (the right-hand one at a node), 0 beyond the polyline
    i = np.clip(np.searchsorted(road_x, x, side="right") - 1, 0, len(road_x) - 2)
    s = (road_z[i + 1] - road_z[i]) / (road_x[i + 1] - road_x[i])
    s = np.where((x < road_x[0]) | (x >= road_x[-1]), 0.0, s)
    return EffectiveProfile(x, np.array([1.0]), z[None, :], s[None, :], s[None, :], float(radius_m),
                            "point follower (no enveloping)")
