"""Vectorized ray casting against the world's convex primitives.

Gives the same distances as pymunk's `Space.segment_query_first` along
rays from `origin` to `origin + max_range * direction` (tested to 1e-9 m), at
about a third of its cost for a 360-beam scan: the per-ray Python loop of
pymunk pays ~1 us of call overhead per ray.

The semantics follow Chipmunk's shape queries exactly:
- a polygon is hit on its first edge the ray enters through from outside
  (edges whose outward side the origin is not on are skipped), so a ray that
  starts inside a polygon sees nothing of that polygon;
- a circle is hit at its entry point, and not at all from inside;
- hits beyond `max_range` are not hits;
- a ray starting inside or on any shape hits it at distance 0 (pymunk 7 does
  a point query at the start first).
"""

from __future__ import annotations

import numpy as np

from sim.world import Geometry


class RayCaster:
    """Casts batches of rays against a fixed `Geometry`.

    max_range: ray length [m]; beyond it a ray returns `inf`.
    """

    def __init__(self, geometry: Geometry, max_range: float) -> None:
        self.max_range = float(max_range)
        self.geometry = geometry
        a_list, b_list = [], []
        for poly in geometry.polygons:
            # Chipmunk's plane i runs from vertex i-1 to vertex i.
            a_list.append(np.roll(poly, 1, axis=0))
            b_list.append(poly)
        # Index of each polygon's first edge, to test "origin inside" per polygon.
        counts = [len(p) for p in geometry.polygons]
        self._poly_start = np.cumsum([0] + counts[:-1]).astype(int)
        if a_list:
            a = np.concatenate(a_list)
            b = np.concatenate(b_list)
        else:
            a = b = np.zeros((0, 2))
        e = b - a
        length = np.hypot(e[:, 0], e[:, 1])
        tangent = e / length[:, None] if len(e) else e
        # Outward normal of a CCW edge: the edge direction rotated clockwise.
        self._n = np.stack([tangent[:, 1], -tangent[:, 0]], axis=1) if len(e) else e
        self._t = tangent
        self._nt = np.concatenate([self._n, tangent])         # normals, then tangents
        self._na = np.einsum("ij,ij->i", self._n, a)
        self._ta = np.einsum("ij,ij->i", tangent, a)
        self._tb = np.einsum("ij,ij->i", tangent, b)
        self._mid = (a + b) / 2.0
        self._tmid = (self._ta + self._tb) / 2.0
        self._half = length / 2.0
        self._circles = np.asarray(geometry.circles, dtype=float).reshape(-1, 3)

    def cast(self, origin, directions: np.ndarray) -> np.ndarray:
        """Distances [m] along unit `directions` (n, 2) from `origin` (2,), world frame.

        `inf` where nothing is hit within `max_range`.
        """
        o = np.asarray(origin, dtype=float)
        d_t = np.ascontiguousarray(np.asarray(directions, dtype=float).T)   # (2, n)
        n_rays = d_t.shape[1]
        r_max = self.max_range
        best = np.full(n_rays, np.inf)
        # Arrays are (primitive, ray): the min over primitives runs along rows.
        with np.errstate(divide="ignore", invalid="ignore"):
            if len(self._na):
                plane = o @ self._n.T - self._na      # origin's height above each edge line
                if np.maximum.reduceat(plane, self._poly_start).min() <= 0.0:
                    return np.zeros(n_rays)           # origin inside (or on) a polygon
                rel = self._mid - o
                near = np.hypot(rel[:, 0], rel[:, 1]) - self._half <= r_max
                keep = np.flatnonzero((plane >= 0.0) & near)
                if len(keep):
                    k = len(keep)
                    proj = self._nt[np.concatenate([keep, keep + len(self._na)])] @ d_t
                    nd, td = proj[:k], proj[k:]       # n . d (< 0: heading in), tangent . d
                    t = np.full(nd.shape, np.inf)
                    np.divide(-plane[keep, None], nd, out=t, where=nd < 0.0)
                    # Position of the hit along the edge, relative to the edge's middle.
                    along = t * td
                    along += (o @ self._t[keep].T - self._tmid[keep])[:, None]
                    np.abs(along, out=along)
                    hit = np.where(along <= self._half[keep, None], t, np.inf)
                    np.minimum(best, hit.min(axis=0), out=best)

            if len(self._circles):
                oc = o - self._circles[:, :2]
                r = self._circles[:, 2]
                dist2 = np.einsum("ij,ij->i", oc, oc)
                if np.any(dist2 <= r * r):
                    return np.zeros(n_rays)           # origin inside (or on) a circle
                keep = np.flatnonzero(np.sqrt(dist2) - r <= r_max)
                if len(keep):
                    bb = oc[keep] @ d_t                # d . (o - c)
                    # From outside, the entry is ahead (t >= 0) exactly when the ray
                    # points at the circle; a miss gives NaN, which fails t >= 0.
                    t = np.sqrt(bb * bb - (dist2[keep] - r[keep] ** 2)[:, None])
                    t += bb
                    np.negative(t, out=t)
                    hit = np.where(t >= 0.0, t, np.inf)
                    np.minimum(best, hit.min(axis=0), out=best)
        best[best > r_max] = np.inf
        return best
