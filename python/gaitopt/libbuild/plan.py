"""The continuation plan: which converged neighbour each cell starts from.

The solved cells form a shortest-path tree from the cell nearest (0, 0) over the
4-neighbour grid (Dijkstra); see :mod:`gaitopt.libbuild`.  Variant keys (``"1d-state"``,
``"2d-time+"``, ...) are compared here and in :mod:`gaitopt.libbuild.tasks` only.
"""

from __future__ import annotations

import heapq
from typing import Iterable, Mapping

import numpy as np

from gaitopt import _core as core

__all__ = ["CROSS_VARIANT_COST", "neighbours", "plan_tree", "edge_rank", "liftable", "sources"]

#: Dijkstra weight of a grid edge between different NLP variants (a same-variant edge is 1).
CROSS_VARIANT_COST = 8.0


def neighbours(ix: int, iy: int, nx: int, ny: int) -> Iterable[tuple[int, int]]:
    for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        jx, jy = ix + dx, iy + dy
        if 0 <= jx < nx and 0 <= jy < ny:
            yield jx, jy


def plan_tree(
    gx: np.ndarray,
    gy: np.ndarray,
    solve: set[tuple[int, int]],
    variant: Mapping[tuple[int, int], core.Variant | str],
    cross_cost: float = CROSS_VARIANT_COST,
) -> tuple[dict, dict]:
    """Shortest-path continuation tree over the cells to solve.

    Returns (parent, dist): parent[c] is the cell c is warm-started from (None for roots:
    the cell nearest (0, 0) of each connected component), dist[c] its path cost.  Ties are
    broken toward a same-variant parent, then a one-step gait to lift, then toward the
    smaller |v| of the parent.
    """
    nx, ny = len(gx), len(gy)
    parent: dict = {}
    dist: dict = {}
    remaining = set(solve)
    while remaining:
        root = min(remaining, key=lambda c: (gx[c[0]] ** 2 + gy[c[1]] ** 2, abs(gy[c[1]]), c))
        dist[root], parent[root] = 0.0, None
        heap = [(0.0, 0, root)]
        done = set()
        while heap:
            d, _, c = heapq.heappop(heap)
            if c in done:
                continue
            done.add(c)
            for n in neighbours(*c, nx, ny):
                if n not in solve or n in done:
                    continue
                same = variant[n] == variant[c]
                rank = edge_rank(variant[c], variant[n])
                nd = d + (1.0 if rank < 2 else cross_cost)
                old = dist.get(n)
                better = old is None or nd < old - 1e-9
                if not better and abs(nd - old) <= 1e-9 and parent[n] is not None:
                    # tie: same variant, then a one-step gait to lift, then a trajectory
                    # guess (at the phase switch (0.2, 0.1) from the lifted (0.2, 0), not
                    # from the time-phase (0.1, 0.1): 353-398 iterations from that guess)
                    better = rank < edge_rank(variant[parent[n]], variant[n])
                if better:
                    dist[n], parent[n] = nd, c
                    heapq.heappush(heap, (nd, 0 if same else 1, n))
        remaining -= done
    return parent, dist


def as_variant(v) -> core.Variant:
    """A core.Variant from a Variant or its stored text ("1d-time", "2d-state+", "" for none)."""
    return v if isinstance(v, core.Variant) else core.Variant(str(v))


def edge_rank(parent_variant, child_variant) -> int:
    """0: same variant (primal-dual warm start), 1: a one-step parent lifted to a two-domain
    child (primal-dual), 2: another variant (its trajectories as the guess)."""
    if parent_variant == child_variant:
        return 0
    return 1 if liftable(parent_variant, child_variant) else 2


def liftable(parent_variant, child_variant) -> bool:
    """A one-step parent starts a two-domain child of the same phase with a primal-dual
    point (its lift, GaitProblem.two_domain_start): as good an edge as a same-variant one.
    Variants or their stored text."""
    return as_variant(child_variant).lifts_from(as_variant(parent_variant))


def sources(c, parent, state, variant, name, nx, ny, solve_set) -> list:
    """Converged neighbours of c to start from, best first: the tree parent, same-variant
    neighbours, then any neighbour (its trajectories as the guess)."""
    cands = []
    p = parent.get(c)
    if p is not None and state.get(p) == "ok":
        cands.append(p)
    nbrs = [n for n in neighbours(*c, nx, ny) if n in solve_set and state.get(n) == "ok" and n != p]
    nbrs.sort(key=lambda n: (variant[n] != variant[c], n))
    cands += nbrs
    return [
        [name[n], "warm" if variant[n] == variant[c] or liftable(variant[n], variant[c]) else "guess"] for n in cands
    ]
