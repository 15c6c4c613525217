"""Neighbour search: cell list + Verlet lists with a skin, O(N).

Two half lists in CSR form, both indexed by grain i:
- grain-grain: for i, slots gg_start[i]..gg_start[i+1] hold partners j > i;
- grain-bead: for i, slots gb_start[i]..gb_start[i+1] hold bead indices b
  (bottom beads first, then top beads).
Each slot has a shear-history vector; a rebuild carries the history of every
pair that is in both the old and the new list. Bead-bead pairs never enter.
Periodic in x and y (minimum image), open in z (cell index clamped).
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _cell_grid(lx, ly, z_lo, z_hi, cutoff):
    ncx = max(3, int(lx / cutoff))
    ncy = max(3, int(ly / cutoff))
    ncz = max(1, int((z_hi - z_lo) / cutoff))
    return ncx, ncy, ncz


@njit(cache=True)
def _bin(points, lx, ly, z_lo, z_hi, ncx, ncy, ncz):
    """Counting sort of points into cells: returns (cell_start, members, cell_of)."""
    n = points.shape[0]
    ncell = ncx * ncy * ncz
    cell_of = np.empty(n, np.int64)
    counts = np.zeros(ncell + 1, np.int64)
    dz_cell = (z_hi - z_lo) / ncz
    for p in range(n):
        cx = int(np.floor(points[p, 0] / lx * ncx)) % ncx
        cy = int(np.floor(points[p, 1] / ly * ncy)) % ncy
        cz = int(np.floor((points[p, 2] - z_lo) / dz_cell))
        cz = min(max(cz, 0), ncz - 1)
        c = (cz * ncy + cy) * ncx + cx
        cell_of[p] = c
        counts[c + 1] += 1
    for c in range(ncell):
        counts[c + 1] += counts[c]
    fill = counts[:-1].copy()
    members = np.empty(n, np.int64)
    for p in range(n):
        c = cell_of[p]
        members[fill[c]] = p
        fill[c] += 1
    return counts, members, cell_of


@njit(cache=True)
def _min_image(d, l):
    if d > 0.5 * l:
        return d - l
    if d < -0.5 * l:
        return d + l
    return d


@njit(cache=True)
def _pair_pass(position, bead_position, lx, ly, z_lo, z_hi, cutoff, gg_start, gg_j, gb_start, gb_b, fill):
    """One pass over grain i's 27 cells. fill=False counts into *_start[i+1]; fill=True writes partners."""
    n = position.shape[0]
    points = np.concatenate((position, bead_position))
    ncx, ncy, ncz = _cell_grid(lx, ly, z_lo, z_hi, cutoff)
    cell_start, members, cell_of = _bin(points, lx, ly, z_lo, z_hi, ncx, ncy, ncz)
    cut2 = cutoff * cutoff
    for i in range(n):
        c = cell_of[i]
        cx = c % ncx
        cy = (c // ncx) % ncy
        cz = c // (ncx * ncy)
        kg = gg_start[i] if fill else 0
        kb = gb_start[i] if fill else 0
        for dzc in range(-1, 2):
            zc = cz + dzc
            if zc < 0 or zc >= ncz:
                continue
            for dyc in range(-1, 2):
                yc = (cy + dyc) % ncy
                for dxc in range(-1, 2):
                    xc = (cx + dxc) % ncx
                    cell = (zc * ncy + yc) * ncx + xc
                    for m in range(cell_start[cell], cell_start[cell + 1]):
                        p = members[m]
                        if p < n and p <= i:
                            continue
                        dx = _min_image(position[i, 0] - points[p, 0], lx)
                        dy = _min_image(position[i, 1] - points[p, 1], ly)
                        dz = position[i, 2] - points[p, 2]
                        if dx * dx + dy * dy + dz * dz >= cut2:
                            continue
                        if p < n:
                            if fill:
                                gg_j[kg] = p
                            kg += 1
                        else:
                            if fill:
                                gb_b[kb] = p - n
                            kb += 1
        if not fill:
            gg_start[i + 1] = kg
            gb_start[i + 1] = kb


@njit(cache=True)
def build_lists(position, bead_position, lx, ly, z_lo, z_hi, cutoff):
    """Half lists of all grain-grain and grain-bead pairs closer than cutoff.

    Returns gg_start (N+1), gg_j, gb_start (N+1), gb_b (int64 arrays).
    Two passes (count, then fill) so that the arrays are sized exactly.
    """
    n = position.shape[0]
    gg_start = np.zeros(n + 1, np.int64)
    gb_start = np.zeros(n + 1, np.int64)
    empty = np.empty(0, np.int64)
    _pair_pass(position, bead_position, lx, ly, z_lo, z_hi, cutoff, gg_start, empty, gb_start, empty, False)
    for i in range(n):
        gg_start[i + 1] += gg_start[i]
        gb_start[i + 1] += gb_start[i]
    gg_j = np.empty(gg_start[n], np.int64)
    gb_b = np.empty(gb_start[n], np.int64)
    _pair_pass(position, bead_position, lx, ly, z_lo, z_hi, cutoff, gg_start, gg_j, gb_start, gb_b, True)
    return gg_start, gg_j, gb_start, gb_b


@njit(cache=True)
def carry_history(old_start, old_partner, old_shear, new_start, new_partner):
    """Shear history for the new list: each pair's old vector if it was listed, else zero."""
    new_shear = np.zeros((new_partner.shape[0], 3))
    n = new_start.shape[0] - 1
    for i in range(n):
        for k in range(new_start[i], new_start[i + 1]):
            j = new_partner[k]
            for m in range(old_start[i], old_start[i + 1]):
                if old_partner[m] == j:
                    new_shear[k, 0] = old_shear[m, 0]
                    new_shear[k, 1] = old_shear[m, 1]
                    new_shear[k, 2] = old_shear[m, 2]
                    break
    return new_shear


@njit(cache=True)
def max_displacements(position, ref_position, dx_plate, lx, ly):
    """Largest grain displacement since the last build, and largest one relative to the top plate."""
    d_max2 = 0.0
    d_rel2 = 0.0
    for i in range(position.shape[0]):
        dx = _min_image(position[i, 0] - ref_position[i, 0], lx)
        dy = _min_image(position[i, 1] - ref_position[i, 1], ly)
        dz = position[i, 2] - ref_position[i, 2]
        d2 = dx * dx + dy * dy + dz * dz
        if d2 > d_max2:
            d_max2 = d2
        r2 = (dx - dx_plate) ** 2 + dy * dy + dz * dz
        if r2 > d_rel2:
            d_rel2 = r2
    return np.sqrt(d_max2), np.sqrt(d_rel2)


@njit(cache=True)
def needs_rebuild(position, ref_position, dx_plate, lx, ly, skin):
    """True when some pair may have come within contact unseen.

    Grain-grain pairs close in by at most 2 max|dx|, grain-bottom-bead pairs by
    max|dx| and grain-top-bead pairs by max|dx - dX| (the top beads move by the
    plate's dX), so the rule is 2 max|dx| > skin or max|dx - dX| > skin.
    """
    d_max, d_rel = max_displacements(position, ref_position, dx_plate, lx, ly)
    return 2.0 * d_max > skin or d_rel > skin
