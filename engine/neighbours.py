"""Neighbour search: cell list + Verlet lists with a skin, O(N).

Two half lists in CSR form, both indexed by grain i:
- grain-grain: for i, slots gg_start[i]..gg_start[i+1] hold partners j > i;
- grain-bead: for i, slots gb_start[i]..gb_start[i+1] hold bead indices b
  (bottom beads first, then top beads).
Each slot has a shear-history vector; a rebuild carries the history of every
pair that is in both the old and the new list, across a renumbering of the
grains (carry_history). Bead-bead pairs never enter. Periodic in x and y: each
slot keeps the periodic image of its pair, fixed at the build (the engine wraps
positions only at builds); open in z (cell index clamped). A rebuild is due when
the displacements since the last one use up the skin (needs_rebuild).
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
    """Counting sort of points into cells: returns (cell_start, members), members in cell
    order and, within a cell, in index order."""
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
    return counts, members


@njit(cache=True)
def _min_image(d, l):
    if d > 0.5 * l:
        return d - l
    if d < -0.5 * l:
        return d + l
    return d


# the 13 neighbour cells "after" a cell: each unordered pair of neighbouring cells once
HALF_STENCIL = np.array([(dx, dy, 1) for dy in (-1, 0, 1) for dx in (-1, 0, 1)]
                        + [(dx, 1, 0) for dx in (-1, 0, 1)] + [(1, 0, 0)], dtype=np.int64)


@njit(cache=True)
def _csr_by_row(rows, partners, images, count, n):
    """Counting sort of `count` (row, partner, image) entries into CSR by row, keeping order."""
    start = np.zeros(n + 1, np.int64)
    for k in range(count):
        start[rows[k] + 1] += 1
    for i in range(n):
        start[i + 1] += start[i]
    fill = start[:-1].copy()
    out = np.empty(count, np.int64)
    out_images = np.empty((count, 2))
    for k in range(count):
        r = rows[k]
        out[fill[r]] = partners[k]
        out_images[fill[r], 0] = images[k, 0]
        out_images[fill[r], 1] = images[k, 1]
        fill[r] += 1
    return start, out, out_images


@njit(cache=True, inline="always")
def _wrap(c, n, length):
    """Cell index c (one step outside [0, n) at most) wrapped, and the image shift of its contents."""
    if c < 0:
        return c + n, -length
    if c >= n:
        return c - n, length
    return c, 0.0


@njit(cache=True)
def _sorted_coordinates(points, members):
    m = members.shape[0]
    xs = np.empty(m)
    ys = np.empty(m)
    zs = np.empty(m)
    for k in range(m):
        p = members[k]
        xs[k] = points[p, 0]
        ys[k] = points[p, 1]
        zs[k] = points[p, 2]
    return xs, ys, zs


@njit(cache=True, inline="always")
def _pairs_between(xs, ys, zs, members, a0, a1, ox, oy, oz, om, b0, b1, sx, sy, cut2, same,
                   rows, partners, images, count, row_is_min):
    """Pairs closer than cutoff between points a0..a1 of one cell and b0..b1 of another, with
    separation x_a - x_b - (sx, sy); `same`: the two are one cell, each pair once.
    Row/partner: (min, max) grain indices if row_is_min, else (first cell's, second cell's);
    the image is the shift to subtract from x_row - x_partner."""
    capacity = rows.shape[0]
    for ma in range(a0, a1):
        xa = xs[ma] - sx
        ya = ys[ma] - sy
        za = zs[ma]
        for mb in range(ma + 1 if same else b0, b1):
            dx = xa - ox[mb]
            dy = ya - oy[mb]
            dz = za - oz[mb]
            if dx * dx + dy * dy + dz * dz < cut2:
                if count < capacity:
                    p = members[ma]
                    q = om[mb]
                    sign = 1.0
                    if row_is_min and q < p:
                        p, q = q, p
                        sign = -1.0
                    rows[count] = p
                    partners[count] = q
                    images[count, 0] = sign * sx
                    images[count, 1] = sign * sy
                count += 1
    return count


@njit(cache=True)
def _collect_pairs(position, bead_position, lx, ly, z_lo, z_hi, cutoff, stencil, gg_rows, gg_partners,
                   gg_images, gb_rows, gb_partners, gb_images):
    """All grain-grain pairs (own cell + 13-cell half stencil, each pair once) and grain-bead
    pairs (27 cells around each bead cell) closer than cutoff, looping over pairs of cells.
    Coordinates are copied in cell order, and wrapped cells carry an image shift, so the inner
    loop streams memory with no minimum-image branch. Returns the two counts (a count larger
    than its buffer: call again with a bigger one)."""
    ncx, ncy, ncz = _cell_grid(lx, ly, z_lo, z_hi, cutoff)
    g_start, g_members = _bin(position, lx, ly, z_lo, z_hi, ncx, ncy, ncz)
    b_start, b_members = _bin(bead_position, lx, ly, z_lo, z_hi, ncx, ncy, ncz)
    gx, gy, gz = _sorted_coordinates(position, g_members)
    bx, by, bz = _sorted_coordinates(bead_position, b_members)
    cut2 = cutoff * cutoff
    n_gg = 0
    n_gb = 0
    for cz in range(ncz):
        for cy in range(ncy):
            for cx in range(ncx):
                c = (cz * ncy + cy) * ncx + cx
                a0 = g_start[c]
                a1 = g_start[c + 1]
                if a1 > a0:
                    n_gg = _pairs_between(gx, gy, gz, g_members, a0, a1, gx, gy, gz, g_members, a0, a1, 0.0, 0.0,
                                          cut2, True, gg_rows, gg_partners, gg_images, n_gg, True)
                    for s in range(stencil.shape[0]):
                        zc = cz + stencil[s, 2]
                        if zc >= ncz:
                            continue
                        yc, sy = _wrap(cy + stencil[s, 1], ncy, ly)
                        xc, sx = _wrap(cx + stencil[s, 0], ncx, lx)
                        other = (zc * ncy + yc) * ncx + xc
                        n_gg = _pairs_between(gx, gy, gz, g_members, a0, a1, gx, gy, gz, g_members,
                                              g_start[other], g_start[other + 1], sx, sy, cut2, False,
                                              gg_rows, gg_partners, gg_images, n_gg, True)
                c0 = b_start[c]
                c1 = b_start[c + 1]
                if c1 == c0:
                    continue
                for dzc in range(-1, 2):
                    zc = cz + dzc
                    if zc < 0 or zc >= ncz:
                        continue
                    for dyc in range(-1, 2):
                        yc, sy = _wrap(cy + dyc, ncy, ly)
                        for dxc in range(-1, 2):
                            xc, sx = _wrap(cx + dxc, ncx, lx)
                            other = (zc * ncy + yc) * ncx + xc
                            # grains of the neighbour cell against the beads of this one
                            n_gb = _pairs_between(gx, gy, gz, g_members, g_start[other], g_start[other + 1],
                                                  bx, by, bz, b_members, c0, c1, -sx, -sy, cut2, False,
                                                  gb_rows, gb_partners, gb_images, n_gb, False)
    return n_gg, n_gb


@njit(cache=True)
def build_lists_with_images(position, bead_position, lx, ly, z_lo, z_hi, cutoff):
    """Half lists of all grain-grain and grain-bead pairs closer than cutoff, for points
    wrapped into the box. Returns gg_start (N+1), gg_j (partners j > i in row i), gg_image,
    gb_start (N+1), gb_b, gb_image; an image (k, 2) is the (x, y) shift such that the
    pair's separation is x_row - x_partner - image, valid while nothing is re-wrapped.
    One pass over the cells, into buffers sized from a density estimate (a second pass,
    with exact buffers, only if they were too small).
    """
    n = position.shape[0]
    gg_rows = np.empty(8 * n + 16, np.int64)
    gg_partners = np.empty(8 * n + 16, np.int64)
    gg_images = np.empty((8 * n + 16, 2))
    gb_rows = np.empty(2 * n + 16, np.int64)
    gb_partners = np.empty(2 * n + 16, np.int64)
    gb_images = np.empty((2 * n + 16, 2))
    n_gg, n_gb = _collect_pairs(position, bead_position, lx, ly, z_lo, z_hi, cutoff, HALF_STENCIL,
                                gg_rows, gg_partners, gg_images, gb_rows, gb_partners, gb_images)
    if n_gg > gg_rows.shape[0] or n_gb > gb_rows.shape[0]:
        gg_rows = np.empty(n_gg, np.int64)
        gg_partners = np.empty(n_gg, np.int64)
        gg_images = np.empty((n_gg, 2))
        gb_rows = np.empty(n_gb, np.int64)
        gb_partners = np.empty(n_gb, np.int64)
        gb_images = np.empty((n_gb, 2))
        _collect_pairs(position, bead_position, lx, ly, z_lo, z_hi, cutoff, HALF_STENCIL,
                       gg_rows, gg_partners, gg_images, gb_rows, gb_partners, gb_images)
    gg_start, gg_j, gg_image = _csr_by_row(gg_rows, gg_partners, gg_images, n_gg, n)
    gb_start, gb_b, gb_image = _csr_by_row(gb_rows, gb_partners, gb_images, n_gb, n)
    return gg_start, gg_j, gg_image, gb_start, gb_b, gb_image


@njit(cache=True)
def build_lists(position, bead_position, lx, ly, z_lo, z_hi, cutoff):
    """The lists of build_lists_with_images without the images (for minimum-image users)."""
    gg_start, gg_j, _, gb_start, gb_b, _ = build_lists_with_images(position, bead_position, lx, ly, z_lo, z_hi,
                                                                   cutoff)
    return gg_start, gg_j, gb_start, gb_b


@njit(cache=True)
def _find(start, partner, row, p):
    for m in range(start[row], start[row + 1]):
        if partner[m] == p:
            return m
    return -1


@njit(cache=True)
def carry_history(old_start, old_partner, old_shear, new_start, new_partner, old_index, partners_are_grains):
    """Shear history for the new list: each pair's old vector if it was listed, else zero.

    The grains may have been renumbered: new grain i was old grain old_index[i]. For
    grain-grain lists a pair may then sit in the other grain's old row: there its vector,
    seen from the other grain, has the opposite sign.
    """
    new_shear = np.zeros((new_partner.shape[0], 3))
    n = new_start.shape[0] - 1
    for i in range(n):
        oi = old_index[i]
        for k in range(new_start[i], new_start[i + 1]):
            oj = old_index[new_partner[k]] if partners_are_grains else new_partner[k]
            m = _find(old_start, old_partner, oi, oj)
            sign = 1.0
            if m < 0 and partners_are_grains:
                m = _find(old_start, old_partner, oj, oi)
                sign = -1.0
            if m >= 0:
                new_shear[k, 0] = sign * old_shear[m, 0]
                new_shear[k, 1] = sign * old_shear[m, 1]
                new_shear[k, 2] = sign * old_shear[m, 2]
    return new_shear


@njit(cache=True)
def cell_order(position, lx, ly, z_lo, z_hi, cutoff):
    """Grains in the order of their cells (z slowest, x fastest), index order within a cell:
    numbered so, neighbours sit close in memory and a block of numbers is a slab in z."""
    ncx, ncy, ncz = _cell_grid(lx, ly, z_lo, z_hi, cutoff)
    _, members = _bin(position, lx, ly, z_lo, z_hi, ncx, ncy, ncz)
    return members


@njit(cache=True)
def displacement_measures(px, py, pz, rx, ry, rz, dx_plate, lx, ly, skin, z_bot, z_top, reach_bot, reach_top):
    """For one grain at p that was at r at the last build: (|dr - u(z_r)|^2, whether it moved
    more than skin relative to a plate whose beads it could reach). See needs_rebuild."""
    dx = _min_image(px - rx, lx)
    dy = _min_image(py - ry, ly)
    dz = pz - rz
    frac = min(max((rz - z_bot) / (z_top - z_bot), 0.0), 1.0)
    ex = dx - dx_plate * frac
    too_far = ((rz < reach_bot and dx * dx + dy * dy + dz * dz > skin * skin)
               or (rz > reach_top and (dx - dx_plate) ** 2 + dy * dy + dz * dz > skin * skin))
    return ex * ex + dy * dy + dz * dz, too_far


@njit(cache=True)
def rebuild_due(d_max2, too_far, dx_plate, z_bot, z_top, cutoff, skin):
    return too_far or 2.0 * np.sqrt(d_max2) + abs(dx_plate) / (z_top - z_bot) * cutoff > skin


@njit(cache=True)
def needs_rebuild(position, ref_position, dx_plate, lx, ly, skin, cutoff, z_bot, z_top, reach_bot, reach_top):
    """True when some pair may have come within contact distance unseen since the last build.

    The grains are compared with the affine shear displacement u(z) = dX clip((z - z_bot) /
    (z_top - z_bot), 0, 1) e_x of the plate's dX, with slope L = |dX| / (z_top - z_bot).
    With D = max_i |dr_i - u(z_i at build)|, a pair that was farther apart than the list
    cutoff r_c + skin is still farther than r_c while 2 D + L (r_c + skin) <= skin. So a
    shear flow that follows the plates rebuilds only for its non-affine motion, not for the
    plate's travel (with dX = 0 this is the usual 2 max |dr| <= skin). Grain-bead pairs: a
    grain that was within reach of a plate's beads (z below reach_bot, above reach_top) may
    move by at most skin relative to that plate.
    """
    d_max2 = 0.0
    for i in range(position.shape[0]):
        d2, too_far = displacement_measures(position[i, 0], position[i, 1], position[i, 2], ref_position[i, 0],
                                            ref_position[i, 1], ref_position[i, 2], dx_plate, lx, ly, skin,
                                            z_bot, z_top, reach_bot, reach_top)
        if too_far:
            return True
        d_max2 = max(d_max2, d2)
    return rebuild_due(d_max2, False, dx_plate, z_bot, z_top, cutoff, skin)
