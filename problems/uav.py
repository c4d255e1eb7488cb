"""Multi-drone 3D path planning (the seed study's sections 2 and 5.2), as resolved by shared/specs/uav.md.

Five drones fly from (0, 0, 0) to (1000, 1000, 0) over the terrain max(Z1, Z2) (D4, D5). The decision vector
holds the absolute (x, y, z) of each drone's 8 interior waypoints, drone-major (D1, D2, D3). Each drone's
trajectory is the clamped cubic B-spline of its 10 waypoints, sampled at K = 100 parameter values (D6).
Cost: path length on the curve, height band, yaw and pitch on the control polygon (D7), terrain collision and
drone-drone conflicts (the corrected rule, D10) on the interior curve samples (D9), counts rescaled by
rho = 8/98 (D8), weights (100, 1, 2, 3, 3), 100 per violation. Variants: ``waypoints`` (everything on the 10
waypoints), ``literal`` (the seed's start-in-obstacle sum and pitch without the last leg), ``structured``
(the problem-aware initial sampler of section 12).

One code path (``analyse``) computes the cost, the counts and every metric, so the metrics cannot drift from
the cost; the evaluation is vectorized over the population.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from harness.problem import Problem, ProblemEntry

M, N_WAYPOINTS, K = 5, 10, 100
START, GOAL = np.zeros(3), np.array([1000.0, 1000.0, 0.0])
YAW_MAX, PITCH_MAX = math.radians(45.0), math.radians(45.0)
Z_LOW, Z_HIGH, D_MIN, Q = 10.0, 950.0, 5.0, 100.0
WEIGHTS = (100.0, 1.0, 2.0, 3.0, 3.0)  # distance, height, turn, obstacle, drone
DIAGONAL = 1000.0 * math.sqrt(2.0)
Z1_MAX = 3.3  # |Z1| <= b + c + e + f + g + 1: a point higher than this can only hit the hills
# Rows per analysis: fewer and numpy's per-call cost dominates, more and the arrays leave the cache (per row,
# 240 rows took 0.68 of the time of 30 and 0.83 of 900 in real runs' batches).
CHUNK = 240
GRID = 125  # squares per side of the tables that bound Z2 on [0, 1000]^2 (8 m squares)
KNOTS = np.array([0, 0, 0, 0, 1 / 7, 2 / 7, 3 / 7, 4 / 7, 5 / 7, 6 / 7, 1, 1, 1, 1], float)
TERMS = ("distance", "height", "turn", "obstacle", "drone")
PAIRS = np.triu_indices(M, 1)
# the same pairs ordered by the gap between their drones: (i, i + 1) for every i, then (i, i + 2), ...
SHIFTED = np.array([(i, i + gap) for gap in range(1, M) for i in range(M - gap)]).T


def incidence(pairs: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """pair -> its two drones, (pairs, M): a conflict of a pair counts for both its drones."""
    n = np.arange(len(pairs[0]))
    out = np.zeros((len(n), M), dtype=np.int64)
    out[n, pairs[0]] = out[n, pairs[1]] = 1
    return out


PAIR_DRONES, SHIFTED_DRONES = incidence(PAIRS), incidence(SHIFTED)

HILLS = {  # (x_c, y_c, x_s, y_s, H) of Table 14
    1: [(250, 200, 110, 105, 505), (420, 800, 90, 140, 745), (720, 340, 150, 140, 605)],
    2: [
        (200, 330, 100, 110, 405),
        (430, 700, 90, 140, 785),
        (200, 730, 110, 120, 390),
        (710, 800, 90, 140, 505),
        (790, 200, 90, 80, 325),
        (570, 210, 100, 110, 545),
    ],
    3: [
        (150, 660, 68, 65, 385),
        (460, 270, 110, 95, 535),
        (740, 80, 80, 50, 425),
        (190, 740, 70, 70, 265),
        (390, 690, 80, 80, 495),
        (710, 710, 90, 160, 705),
        (940, 340, 45, 76, 395),
        (390, 890, 50, 50, 295),
        (840, 890, 60, 70, 495),
        (290, 110, 50, 60, 355),
    ],
}


def bspline_basis(u: np.ndarray, knots: np.ndarray = KNOTS, order: int = 4) -> np.ndarray:
    """Cox-de Boor basis N_{i,order}(u) for every u: shape (len(u), len(knots) - order). The degree-0
    indicator is half-open, with the last non-empty span closed at u = 1 (erratum of eq. 7)."""
    u = np.asarray(u, float)
    n_spans = len(knots) - 1
    last = max(i for i in range(n_spans) if knots[i] < knots[i + 1])
    B = np.zeros((len(u), n_spans))
    for i in range(n_spans):
        if knots[i] < knots[i + 1]:
            B[:, i] = (knots[i] <= u) & ((u < knots[i + 1]) | ((i == last) & (u == knots[i + 1])))
    for k in range(2, order + 1):
        nxt = np.zeros((len(u), n_spans - k + 1))
        for i in range(n_spans - k + 1):
            left, right = knots[i + k - 1] - knots[i], knots[i + k] - knots[i + 1]
            if left > 0:
                nxt[:, i] += (u - knots[i]) / left * B[:, i]
            if right > 0:
                nxt[:, i] += (knots[i + k] - u) / right * B[:, i + 1]
        B = nxt
    return B


def z1(x: np.ndarray, y: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """Base terrain, eq. (1) with a = 3 pi, b = 1/10, c = 9/10, d = e = f = 1/2, g = 3/10 (D4)."""
    x, y = x * scale, y * scale
    r = np.sqrt(x * x + y * y)
    return (
        np.sin(y + 3 * math.pi)
        + 0.1 * np.sin(x)
        + 0.9 * np.cos(0.5 * r)
        + 0.5 * np.cos(y)
        + 0.5 * np.sin(0.5 * r)
        + 0.3 * np.cos(y)
    )


def z2(x: np.ndarray, y: np.ndarray, hills: np.ndarray) -> np.ndarray:
    """Obstacle hills, eq. (2): sum of H exp(-((x - xc)/xs)^2 - ((y - yc)/ys)^2) (D5)."""
    if len(hills) == 0:
        return np.zeros(np.shape(x))
    xc, yc, xs, ys, H = hills.T
    ax = (x[..., None] - xc) / xs
    ay = (y[..., None] - yc) / ys
    return np.exp(-(ax * ax + ay * ay)) @ H


def z2_bounds(hills: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flat tables of a lower and an upper bound of ``z2`` on each square of a GRID x GRID grid over
    [0, 1000]^2, framed by squares for everything outside (and NaN), bounded by -inf and inf; indexed by
    ``cells``. The bounds hold whatever the rounding of ``z2``: each square is widened by 1e-6, and the
    bounds by a relative 1e-9 and an absolute 1e-300."""
    edges = np.linspace(0.0, 1000.0, GRID + 1)

    def factors(c: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # exp(-a^2) at the nearest and the farthest point of each interval, per hill: (GRID, hills)
        a0 = (edges[:-1, None] - 1e-6 - c) / s
        a1 = (edges[1:, None] + 1e-6 - c) / s
        near = np.where((a0 < 0) & (a1 > 0), 0.0, np.minimum(a0 * a0, a1 * a1))
        return np.exp(-near), np.exp(-np.maximum(a0 * a0, a1 * a1))

    xc, yc, xs, ys, H = hills.T
    (x_near, x_far), (y_near, y_far) = factors(xc, xs), factors(yc, ys)
    lo = np.full((GRID + 2, GRID + 2), -np.inf)
    hi = np.full((GRID + 2, GRID + 2), np.inf)
    lo[1:-1, 1:-1] = (x_far * H) @ y_far.T * (1 - 1e-9)  # exp(-ax^2 - ay^2) = exp(-ax^2) exp(-ay^2)
    lo[lo < 1e-290] = 0.0
    hi[1:-1, 1:-1] = (x_near * H) @ y_near.T * (1 + 1e-9) + 1e-300
    return lo.ravel(), hi.ravel()


def cells(xy: np.ndarray, inside: bool) -> np.ndarray:
    """The index into the ``z2_bounds`` tables of each point's grid square, from its (x, y) stacked on
    the first axis. A coordinate's square is 1..GRID inside [0, 1000), 0 or GRID + 1 outside or NaN.
    ``inside``: every point lies in [0, 1000 (1 + 1e-15)]^2, so its squares need no clamping (1..GRID + 1)."""
    s = np.multiply(xy, GRID / 1000.0)
    s += 1.0
    if not inside:
        np.fmax(s, 0.0, out=s)  # fmax takes 0 for NaN
        np.fmin(s, GRID + 1.0, out=s)
    sx, sy = s.astype(np.int32)  # the squares fit; int32 converts 4 times as fast as int64
    sx *= GRID + 2
    sx += sy
    return sx


def sampled(basis: np.ndarray, W: np.ndarray) -> np.ndarray:
    """The points of every path at the basis's parameter values, coordinate- then drone-major (3, M, P, n),
    from the drone-major waypoints W (P, M, 10, 3). One product per row, ``basis @ (10, M 3) waypoints``,
    and for a longer basis than K rows (the verification grid) one per block of K rows: each sample is then
    the same chain of fused multiply-adds over the waypoints as from a product per path, under every FMA
    kernel of OpenBLAS. Other products are not: under Haswell's and Zen's kernels the last of an odd number
    of basis rows rounds otherwise, and a (P M 3, 10) @ (10, n) product did too (SkylakeX's kernels do
    not)."""
    per_row = W.transpose(0, 2, 1, 3).reshape(len(W), N_WAYPOINTS, M * 3)
    n = len(basis)
    if n <= K:
        points = np.matmul(basis, per_row)
    else:
        blocks = np.zeros((-(-n // K), K, N_WAYPOINTS))
        blocks.reshape(-1, N_WAYPOINTS)[:n] = basis
        points = np.concatenate([np.matmul(b, per_row) for b in blocks], axis=1)[:, :n]
    # Transposed a few rows at a time: the source then stays in the cache through all 15 coordinate rows
    # (a whole-array transpose reads every cache line of it 15 times, several times slower).
    out = np.empty((3, M, len(W), n))
    for r in range(0, len(W), 4):
        out[:, :, r : r + 4] = points[r : r + 4].reshape(-1, n, M, 3).transpose(3, 2, 0, 1)
    return out


def terrain(x: np.ndarray, y: np.ndarray, hills: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """Z = max(Z1, Z2), eq. (3)."""
    return np.maximum(z1(x, y, scale), z2(x, y, hills))


@dataclass(frozen=True)
class Settings:
    mode: str = "curve"  # or "waypoints"
    pitch_last_leg: bool = True  # D11; False is the seed's literal sum
    start_in_obstacle: bool = False  # True: the seed's eq. (17) from i = 1, +300 per drone
    structured: bool = False  # the problem-aware initial sampler of section 12
    base_scale: float = 1.0


class UAV(Problem):
    """One multi-drone scenario (1, 2 or 3) with the evaluation settings of a variant (spec section 6)."""

    family = "uav"
    stacks = True

    def __init__(self, name: str, scenario: int, settings: Settings = Settings(), hills: Any = None) -> None:
        super().__init__(name, M * 8 * 3, 0.0, 1000.0, f_opt=None)
        self.scenario = scenario
        self.settings = settings
        self.hills = np.asarray(HILLS[scenario] if hills is None else hills, float).reshape(-1, 5)
        u = np.linspace(0.0, 1.0, K)
        self.B = bspline_basis(u) if settings.mode == "curve" else np.eye(N_WAYPOINTS)
        # rho rescales sample counts to the seed's per-waypoint scale (D8)
        self.rho = (N_WAYPOINTS - 2) / (K - 2) if settings.mode == "curve" else 1.0
        fine = np.linspace(1 / 99, 98 / 99, 9701)
        self.B_verify = bspline_basis(fine)
        self.z2_lo, self.z2_hi = z2_bounds(self.hills)
        # below this in a square, a point may be under the hills or the base terrain; above it, under neither
        self.reach = np.maximum(self.z2_hi, Z1_MAX)

    # -- the one analysis -------------------------------------------------------------------------------

    def waypoints(self, X: np.ndarray) -> np.ndarray:
        """(P, 5, 10, 3): start, the 8 interior waypoints of each drone, goal."""
        P = len(X)
        inner = X.reshape(P, M, 8, 3)
        ends = np.broadcast_to(START, (P, M, 1, 3)), np.broadcast_to(GOAL, (P, M, 1, 3))
        return np.concatenate([ends[0], inner, ends[1]], axis=2)

    def analyse(
        self, X: np.ndarray, full: bool = False, basis: np.ndarray | None = None
    ) -> dict[str, np.ndarray]:
        """Counts, weighted terms and total for every row of X (P, 120); with ``full`` every metric too.

        ``basis`` replaces the sampling for collision and separation (the verification grid); the path
        length and the polygon terms always use the problem's own sampling.
        """
        # The samples coordinate- then drone-major, (3, M, P, K): the elementwise work runs on contiguous
        # rows, and a drone's samples minus another's on contiguous blocks.
        waypoints = self.waypoints(X)
        W = np.moveaxis(waypoints, -1, 0)  # (3, P, M, 10)
        xyz = sampled(self.B, waypoints)
        out: dict[str, np.ndarray] = {}
        # Segments as differences along the flat array, a quarter of the time of a (3, P, M, K - 1) slice;
        # the last of each path's row spans two paths and is left out.
        flat = xyz.reshape(-1)
        seg = np.empty(xyz.shape)
        seg.reshape(-1)[-1] = 0.0
        np.subtract(flat[1:], flat[:-1], out=seg.reshape(-1)[:-1])
        sq = seg * seg if full else np.multiply(seg, seg, out=seg)  # in place, unless ``full`` keeps them
        horizontal = np.add(sq[0], sq[1], out=None if full else sq[0])
        squared = np.add(horizontal, sq[2], out=None if full else sq[0])
        length = np.sqrt(squared, out=squared)[..., :-1].sum(axis=2).T  # (P, M)
        # polygon terms (D7)
        lx, ly, lz = W[..., 1:] - W[..., :-1]  # legs, (P, M, 9) each
        h = np.sqrt(lx * lx + ly * ly)
        dot = lx[..., :-1] * lx[..., 1:] + ly[..., :-1] * ly[..., 1:]
        hh = h[..., :-1] * h[..., 1:]
        with np.errstate(invalid="ignore", divide="ignore"):
            yaw = np.where(
                hh < 1e-12, 0.0, np.arccos(np.clip(dot / np.where(hh < 1e-12, 1.0, hh), -1.0, 1.0))
            )
        pitch = np.arctan2(np.abs(lz), h)
        if not self.settings.pitch_last_leg:
            pitch = pitch[..., :-1]
        z_inner = W[2, :, :, 1:-1]
        n_height = ((z_inner < Z_LOW) | (z_inner > Z_HIGH)).sum(axis=2)
        n_yaw = (yaw > YAW_MAX).sum(axis=2)
        n_pitch = (pitch > PITCH_MAX).sum(axis=2)
        # interior samples (D9): collision and separation
        # the paths for collision and separation; with a basis, zero rows stand for the start and the goal,
        # which both skip
        paths = xyz if basis is None else np.pad(sampled(basis, waypoints), ((0, 0),) * 3 + ((1, 1),))
        if full:
            # (3, P, M, samples), the order in which z2's matrix-vector product has always seen them
            inner = np.ascontiguousarray(paths[..., 1:-1].transpose(0, 2, 1, 3))
            x, y, z = inner
            clearance = z - np.maximum(z1(x, y, self.settings.base_scale), z2(x, y, self.hills))
            n_obs = (clearance < 0).sum(axis=2)
            d = inner[:, :, PAIRS[0]] - inner[:, :, PAIRS[1]]  # (3, P, 10 pairs, samples)
            d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
            close = (d2 < D_MIN * D_MIN).sum(axis=2)  # per pair; each conflict counts for both drones (D10)
        else:
            # the samples of waypoints in the box lie in it: each is a sum of waypoints with weights >= 0
            # that add up to 1 within rounding
            n_obs = self.terrain_hits(paths, inside=X.size == 0 or (X.min() >= 0.0 and X.max() <= 1000.0))
            close = self.close_samples(paths)
        n_conflict = close @ (PAIR_DRONES if full else SHIFTED_DRONES)
        obs = self.rho * Q * n_obs + (Q if self.settings.start_in_obstacle else 0.0)
        per_drone = np.stack(
            [length / DIAGONAL, Q * n_height, Q * (n_yaw + n_pitch), obs, self.rho * Q * n_conflict]
        )
        weighted = (np.asarray(WEIGHTS)[:, None, None] * per_drone).sum(axis=2)  # (5 terms, P)
        out.update(
            total=weighted.sum(axis=0),
            terms=weighted.T,
            length=length,
            n_height=n_height,
            n_yaw=n_yaw,
            n_pitch=n_pitch,
            n_obs=n_obs,
            n_conflict=n_conflict,
        )
        out["feasible"] = (n_height + n_yaw + n_pitch + n_obs + n_conflict == 0).all(axis=1)
        if full:
            curve_pitch = np.arctan2(np.abs(seg[2]), np.sqrt(horizontal))[..., :-1].transpose(1, 0, 2)
            out.update(
                clearance=clearance,
                samples=np.moveaxis(inner, 0, -1),
                yaw=yaw,
                pitch=pitch,
                curve_pitch=curve_pitch,
                min_separation=np.sqrt(d2.min(axis=(1, 2))),
                pair_separation=np.sqrt(d2),
            )
        return out

    def terrain_hits(self, xyz: np.ndarray, inside: bool) -> np.ndarray:
        """Per row and drone, the interior samples of the paths ``xyz`` (3, M, P, K) under the terrain,
        ``z < max(z1, z2)``: (P, M). Only the samples below their grid square's ``reach`` can be; among
        them, the bounds of z2 decide, z2 itself between the bounds and z1 below Z1_MAX. z2 on a subset may
        round differently from z2 on the whole arrays (another matrix-vector kernel) by far less than 1e-12
        relative: should a sample lie closer than that to the hills, z2 of the whole arrays decides, as it
        always has. The subsets are taken in the order of the samples, so z1 and z2 see the same arrays."""
        cell = cells(xyz[:2], inside)
        maybe = xyz[2] < self.reach.take(cell)
        maybe[..., 0] = maybe[..., -1] = False  # start and goal are not interior samples
        at = np.flatnonzero(maybe)
        xm, ym, zm = xyz.reshape(3, -1).take(at, axis=1)
        cm = cell.reshape(-1).take(at)
        hit = zm < self.z2_lo.take(cm)
        unsure = ~hit & (zm < self.z2_hi.take(cm))
        if unsure.any():
            zu, Z2 = zm[unsure], z2(xm[unsure], ym[unsure], self.hills)
            if (np.abs(zu - Z2) > 1e-12 * Z2).all():
                hit[unsure] = zu < Z2
            else:  # z2 of the whole arrays in the rows' order, (P, M, samples), as always
                x, y, z = np.ascontiguousarray(xyz[..., 1:-1].transpose(0, 2, 1, 3))
                under = np.zeros(maybe.shape, bool)
                under[..., 1:-1] = (z < z2(x, y, self.hills)).transpose(1, 0, 2)
                hit = under.reshape(-1).take(at)
        low = (zm < Z1_MAX) & ~hit  # only such points can be under the base terrain
        if low.any():
            hit[low] = zm[low] < z1(xm[low], ym[low], self.settings.base_scale)
        drones, rows, samples = maybe.shape
        return np.bincount(at[hit] // samples, minlength=drones * rows).reshape(drones, rows).T

    @staticmethod
    def close_samples(xyz: np.ndarray) -> np.ndarray:
        """Per row and drone pair, the interior samples of the paths ``xyz`` (3, M, P, K) closer than
        D_MIN, (P, 10 pairs in the order of SHIFTED): the squared distances as in ``full``, only where the
        pair's x differ by less than D_MIN (elsewhere dx^2 alone is D_MIN^2 or more). A gap's pairs are one
        contiguous block, drones gap.. minus drones ..-gap."""
        drones, rows, samples = xyz.shape[1:]
        x = xyz[0]
        dx = np.empty((len(SHIFTED[0]), rows, samples))
        first = 0
        for gap in range(1, drones):
            np.subtract(x[gap:], x[:-gap], out=dx[first : first + drones - gap])
            first += drones - gap
        near = np.abs(dx, out=dx) < D_MIN
        near[..., 0] = near[..., -1] = False  # every path starts and ends at the same points
        at = np.flatnonzero(near)
        pair, row, k = np.unravel_index(at, near.shape)
        i = (SHIFTED[0][pair] * rows + row) * samples + k  # flat positions of the two drones' samples
        j = (SHIFTED[1][pair] * rows + row) * samples + k
        flat = xyz.reshape(3, -1)
        d = flat.take(j, axis=1) - flat.take(i, axis=1)
        close = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < D_MIN * D_MIN
        pairs = len(SHIFTED[0])
        return np.bincount((row * pairs + pair)[close], minlength=rows * pairs).reshape(rows, pairs)

    def _evaluate(self, X: np.ndarray) -> np.ndarray:
        return self.evaluate_feasibility(X)[0]

    def evaluate_feasibility(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values and feasibility of the rows of X, (n, 120), or of a stack of runs, (R, n, 120), analysed
        CHUNK rows at a time. Every quantity of ``analyse`` is computed per row (products per path, sums
        along a row's own axes, counts of a row's own samples), so a row has the same bits in any chunk."""
        X = np.asarray(X, float)
        if X.ndim not in (2, 3) or X.shape[-1] != self.dim:
            return self.evaluate(X), None  # raises the one-line shape error
        rows = X.reshape(-1, self.dim)
        parts = [self._rows(rows[i : i + CHUNK]) for i in range(0, len(rows), CHUNK)]
        total, feasible = (np.concatenate(p).reshape(X.shape[:-1]) for p in zip(*parts, strict=True))
        return total, feasible

    def _rows(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values and feasibility of the rows of X, (P, 120), from one analysis."""
        with np.errstate(invalid="ignore"):
            r = self.analyse(X)
        total = np.where(np.isfinite(X).all(axis=1), r["total"], np.nan)  # NaN coordinates: no cost
        return total, r["feasible"] & np.isfinite(total)

    def describe(self, x: np.ndarray) -> dict[str, Any]:
        """Everything about one decision vector: total, weighted terms, per-drone counts and geometry,
        success (canonical sampling) and verified success (the 9701-point grid), from ``analyse``."""
        x = np.asarray(x, float).reshape(1, -1)
        r = self.analyse(x, full=True)
        v = self.analyse(x, full=True, basis=self.B_verify)
        per_drone = {
            "length": r["length"][0].tolist(),
            "length_ratio": (r["length"][0] / DIAGONAL).tolist(),
            **{k: r[f"n_{k}"][0].tolist() for k in ("height", "yaw", "pitch")},
            "obstacle": r["n_obs"][0].tolist(),
            "conflict": r["n_conflict"][0].tolist(),
            "min_clearance": r["clearance"][0].min(axis=1).tolist(),
            "max_yaw_deg": np.degrees(r["yaw"][0].max(axis=1)).tolist(),
            "max_pitch_deg": np.degrees(r["pitch"][0].max(axis=1)).tolist(),
            "max_curve_pitch_deg": np.degrees(r["curve_pitch"][0].max(axis=1)).tolist(),
        }
        return {
            "total": float(r["total"][0]),
            "terms": dict(zip(TERMS, r["terms"][0].tolist(), strict=True)),
            "per_drone": per_drone,
            "min_separation": float(r["min_separation"][0]),
            "feasible_drones": int(
                sum(
                    all(per_drone[k][i] == 0 for k in ("height", "yaw", "pitch", "obstacle", "conflict"))
                    for i in range(M)
                )
            ),
            "success": bool(r["feasible"][0]),
            "verified_success": bool(v["feasible"][0]),
        }

    def metrics(self, x: np.ndarray) -> dict[str, Any]:
        return self.describe(x)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if not self.settings.structured:
            return super().sample(rng, n)
        # Section 12: per individual and drone, a lateral bow A ~ U(-400, 400) and a height h ~ U(50, 600).
        A = rng.uniform(-400, 400, (n, M, 1))
        hgt = rng.uniform(50, 600, (n, M, 1))
        t = np.arange(1, 9) / 9
        bow = np.sin(np.pi * t)
        pts = np.stack(
            [1000 * t - A * bow / math.sqrt(2), 1000 * t + A * bow / math.sqrt(2), hgt * bow + 20], axis=3
        )
        return np.clip(pts, 0.0, 1000.0).reshape(n, -1)

    def plot(self, x: np.ndarray, path: str | Path, title: str = "") -> list[Path]:
        from problems.uav_plots import plot_solution

        return plot_solution(self, x, Path(path), title)


VARIANTS = {
    "": Settings(),
    "-waypoints": Settings(mode="waypoints"),
    "-literal": Settings(pitch_last_leg=False, start_in_obstacle=True),
    "-structured": Settings(structured=True),
}
DESCRIPTIONS = {
    "": "canonical: B-spline curve sampled at K = 100",
    "-waypoints": "everything on the 10 raw waypoints",
    "-literal": "the seed's literal sums (start counted as an obstacle hit, pitch without the last leg)",
    "-structured": "canonical cost, problem-aware initial sampler (section 12)",
}


def entries() -> list[ProblemEntry]:
    """``uav-1`` .. ``uav-3`` and their variants (decision dimension 120, bounds [0, 1000])."""
    return [
        ProblemEntry(
            f"uav-{s}{suffix}",
            lambda d, s=s, suffix=suffix, settings=settings: UAV(f"uav-{s}{suffix}", s, settings),
            dims=(120,),
            default_dim=120,
            description=f"multi-drone path planning, scenario {'I' * s if s < 4 else s} "
            f"({len(HILLS[s])} hills): {DESCRIPTIONS[suffix]}",
            family="uav",
        )
        for s in (1, 2, 3)
        for suffix, settings in VARIANTS.items()
    ]
