"""Neighbour search: cell list + Verlet lists with a skin, O(N).

Two lists in CSR form, both indexed by grain i, with rows split into blocks of
consecutive grains (one per thread, see forces.py):
- grain-grain: for i in block [first, last), slots gg_start[i]..gg_start[i+1]
  hold partners j > i and j < first. A pair inside a block is listed once, in
  the row of its lower index; a pair across blocks in both rows, so that each
  thread adds forces to its own grains only. With one block these are half
  lists. Who wants each pair once skips slots with j < i.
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
from numba import njit, prange


@njit(cache=True)
def _cell_grid(lx, ly, z_lo, z_hi, cutoff):
    ncx = max(3, int(lx / cutoff))
    ncy = max(3, int(ly / cutoff))
    ncz = max(1, int((z_hi - z_lo) / cutoff))
    return ncx, ncy, ncz


@njit(cache=True)
def _bin(points, lx, ly, z_lo, z_hi, ncx, ncy, ncz):
    """Counting sort of points into cells: returns (cell_start, members, cell_of), members
    in cell order and, within a cell, in index order. x and y are expected in [0, l) (others
    are wrapped here); z is clamped into the grid."""
    n = points.shape[0]
    ncell = ncx * ncy * ncz
    cell_of = np.empty(n, np.int64)
    to_cx = ncx / lx
    to_cy = ncy / ly
    to_cz = ncz / (z_hi - z_lo)
    for p in range(n):
        cx = int(points[p, 0] * to_cx)
        if points[p, 0] < 0.0 or cx >= ncx:
            cx = int(np.floor(points[p, 0] * to_cx)) % ncx
        cy = int(points[p, 1] * to_cy)
        if points[p, 1] < 0.0 or cy >= ncy:
            cy = int(np.floor(points[p, 1] * to_cy)) % ncy
        cz = min(max(int((points[p, 2] - z_lo) * to_cz), 0), ncz - 1)
        cell_of[p] = (cy * ncz + cz) * ncx + cx
    counts = np.zeros(ncell + 1, np.int64)
    for p in range(n):
        counts[cell_of[p] + 1] += 1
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


@njit(cache=True, inline="always")
def _wrap(c, n, length):
    """Cell index c (one step outside [0, n) at most) wrapped, and the image shift of its contents."""
    if c < 0:
        return c + n, -length
    if c >= n:
        return c - n, length
    return c, 0.0


@njit(cache=True, parallel=True)
def _collect_rows(chunks, bounds, position, cell_of, cell_start, bead_position, bead_cell_start, bead_members,
                  bead_layers, ncx, ncy, ncz, lx, ly, cut2, near_cells, near_shift, gg_cap, gg_len, gg_j, gg_image,
                  gb_cap, gb_len, gb_b, gb_image, gg_count, gb_count):
    """Rows of both lists, for grains numbered in cell order (the members of cell c are
    grains cell_start[c] .. cell_start[c + 1] - 1): for grain i of thread block [first,
    last) (`bounds`), grain partners j > i and j < first (a pair across blocks is listed
    in both rows, so that a thread only ever adds force to its own grains), then beads; all
    closer than the cutoff, found in the 27 cells around i's. The rows are built in
    `chunks`, one thread each, balanced for this work (the blocks balance the force pass,
    not this; balanced_blocks makes both). Chunk t writes its slots from gg_cap[t] on (and gb_cap[t]) and counts
    them in gg_count[t]; slots beyond its room gg_cap[t + 1] are counted, not written (the
    caller then retries with more room). near_cells[t], near_shift[t]: the thread's
    scratch. Candidates are written before they are tested and kept by advancing the
    count: no unpredictable branch in the inner loops."""
    for t in prange(chunks.shape[0] - 1):
        begin = chunks[t]
        stop = chunks[t + 1]
        block = 0
        while bounds[block + 1] <= begin and block < bounds.shape[0] - 2:
            block += 1
        at = gg_cap[t]
        end = gg_cap[t + 1]
        at_b = gb_cap[t]
        end_b = gb_cap[t + 1]
        c_first = cell_of[begin] if stop > begin else 0
        c_last = cell_of[stop - 1] if stop > begin else -1
        for c in range(c_first, c_last + 1):
            r0 = max(cell_start[c], begin)
            r1 = min(cell_start[c + 1], stop)
            if r1 <= r0:
                continue
            cz = (c // ncx) % ncz
            near_beads = (bead_layers[cz] > 0 or (cz > 0 and bead_layers[cz - 1] > 0)
                          or (cz < ncz - 1 and bead_layers[cz + 1] > 0))
            # the 27 cells around c (fewer at the z ends) as runs of cells consecutive in x,
            # whose grains are consecutive: run s is cells near_cells[t, s, 0] ..
            # near_cells[t, s, 1] - 1, near_shift[t, s] the (x, y) shift to add to their
            # contents' positions for the images next to c. (Written out here: a call taking
            # the scratch arrays would count references on them from every thread.)
            cx = c % ncx
            cy = c // (ncx * ncz)
            ns = 0
            for dyc in range(-1, 2):
                yc, sy = _wrap(cy + dyc, ncy, ly)
                for dzc in range(-1, 2):
                    zc = cz + dzc
                    if zc < 0 or zc >= ncz:
                        continue
                    row = (yc * ncz + zc) * ncx
                    near_cells[t, ns, 0] = row + max(cx - 1, 0)
                    near_cells[t, ns, 1] = row + min(cx + 2, ncx)
                    near_shift[t, ns, 0] = 0.0
                    near_shift[t, ns, 1] = sy
                    ns += 1
                    if cx == 0:            # the cell beyond x = 0 is the row's last, shifted by -lx
                        near_cells[t, ns, 0] = row + ncx - 1
                        near_cells[t, ns, 1] = row + ncx
                        near_shift[t, ns, 0] = -lx
                        near_shift[t, ns, 1] = sy
                        ns += 1
                    elif cx == ncx - 1:    # the one beyond x = lx the row's first, shifted by +lx
                        near_cells[t, ns, 0] = row
                        near_cells[t, ns, 1] = row + 1
                        near_shift[t, ns, 0] = lx
                        near_shift[t, ns, 1] = sy
                        ns += 1
            for i in range(r0, r1):
                while i >= bounds[block + 1]:
                    block += 1
                first = bounds[block]
                xi = position[i, 0]
                yi = position[i, 1]
                zi = position[i, 2]
                row_start = at
                for s in range(ns):
                    m0 = cell_start[near_cells[t, s, 0]]
                    m1 = cell_start[near_cells[t, s, 1]]
                    sx = near_shift[t, s, 0]
                    sy = near_shift[t, s, 1]
                    # the partners this row lists: members m < first, then m > i
                    for part in range(2):
                        lo = m0 if part == 0 else max(m0, i + 1)
                        hi = min(m1, first) if part == 0 else m1
                        for m in range(lo, hi):
                            dx = xi - position[m, 0] - sx
                            dy = yi - position[m, 1] - sy
                            dz = zi - position[m, 2]
                            if at < end:
                                gg_j[at] = m
                                gg_image[at, 0] = sx
                                gg_image[at, 1] = sy
                            at += dx * dx + dy * dy + dz * dz < cut2
                gg_len[i] = at - row_start
                row_start = at_b
                if near_beads:
                    for s in range(ns):
                        sx = near_shift[t, s, 0]
                        sy = near_shift[t, s, 1]
                        for m in range(bead_cell_start[near_cells[t, s, 0]], bead_cell_start[near_cells[t, s, 1]]):
                            b = bead_members[m]
                            dx = xi - bead_position[b, 0] - sx
                            dy = yi - bead_position[b, 1] - sy
                            dz = zi - bead_position[b, 2]
                            if at_b < end_b:
                                gb_b[at_b] = b
                                gb_image[at_b, 0] = sx
                                gb_image[at_b, 1] = sy
                            at_b += dx * dx + dy * dy + dz * dz < cut2
                gb_len[i] = at_b - row_start
        gg_count[t] = at - gg_cap[t]
        gb_count[t] = at_b - gb_cap[t]


@njit(cache=True, parallel=True)
def _compact(chunks, cap, count, row_len, partner, image):
    """CSR arrays (start, partner, image) from the chunks' slots of _collect_rows."""
    n_blocks = chunks.shape[0] - 1
    n = row_len.shape[0]
    offset = np.zeros(n_blocks + 1, np.int64)
    for t in range(n_blocks):
        offset[t + 1] = offset[t] + count[t]
    start = np.empty(n + 1, np.int64)
    start[n] = offset[n_blocks]
    out = np.empty(offset[n_blocks], np.int64)
    out_image = np.empty((offset[n_blocks], 2))
    for t in prange(n_blocks):
        s = offset[t]
        for i in range(chunks[t], chunks[t + 1]):
            start[i] = s
            s += row_len[i]
        for k in range(count[t]):
            out[offset[t] + k] = partner[cap[t] + k]
            out_image[offset[t] + k, 0] = image[cap[t] + k, 0]
            out_image[offset[t] + k, 1] = image[cap[t] + k, 1]
    return start, out, out_image


@njit(cache=True)
def _capacities(chunks, per_row, extra, exact):
    """Slot offsets of each chunk: per_row slots a row plus extra, or exact counts."""
    n_blocks = chunks.shape[0] - 1
    cap = np.zeros(n_blocks + 1, np.int64)
    for t in range(n_blocks):
        room = exact[t] if exact[t] >= 0 else per_row * (chunks[t + 1] - chunks[t]) + extra
        cap[t + 1] = cap[t] + room
    return cap


@njit(cache=True)
def build_cell_ordered(position, cell_of, cell_start, bead_position, lx, ly, z_lo, z_hi, cutoff, bounds, chunks):
    """The lists for grains numbered in cell order (cell_of, cell_start: their cells and
    each cell's first grain, from cell_bins), rows split into the thread blocks `bounds`
    and built in `chunks` (balanced_blocks), a thread each. Returns
    gg_start (N+1), gg_j, gg_image, gb_start (N+1), gb_b, gb_image; an image (k, 2) is the
    (x, y) shift such that the pair's separation is x_row - x_partner - image, valid while
    nothing is re-wrapped. One pass into buffers sized from a density estimate, a second
    with exact room only if they were too small."""
    n = position.shape[0]
    n_blocks = chunks.shape[0] - 1
    ncx, ncy, ncz = _cell_grid(lx, ly, z_lo, z_hi, cutoff)
    b_start, b_members, b_cell = _bin(bead_position, lx, ly, z_lo, z_hi, ncx, ncy, ncz)
    bead_layers = np.zeros(ncz, np.int64)
    for b in range(b_cell.shape[0]):
        bead_layers[(b_cell[b] // ncx) % ncz] += 1
    near_cells = np.empty((n_blocks, 18, 2), np.int64)
    near_shift = np.empty((n_blocks, 18, 2))
    gg_len = np.empty(n, np.int64)
    gb_len = np.empty(n, np.int64)
    gg_count = np.full(n_blocks, -1, np.int64)
    gb_count = np.full(n_blocks, -1, np.int64)
    for attempt in range(2):
        gg_cap = _capacities(chunks, 8, 64, gg_count)
        gb_cap = _capacities(chunks, 3, 64, gb_count)
        gg_j = np.empty(gg_cap[n_blocks], np.int64)
        gg_image = np.empty((gg_cap[n_blocks], 2))
        gb_b = np.empty(gb_cap[n_blocks], np.int64)
        gb_image = np.empty((gb_cap[n_blocks], 2))
        _collect_rows(chunks, bounds, position, cell_of, cell_start, bead_position, b_start, b_members, bead_layers,
                      ncx, ncy, ncz, lx, ly, cutoff * cutoff, near_cells, near_shift, gg_cap, gg_len, gg_j,
                      gg_image, gb_cap, gb_len, gb_b, gb_image, gg_count, gb_count)
        fits = True
        for t in range(n_blocks):
            fits = fits and gg_count[t] <= gg_cap[t + 1] - gg_cap[t] and gb_count[t] <= gb_cap[t + 1] - gb_cap[t]
        if fits:
            break
    gg_start, gg_j, gg_image = _compact(chunks, gg_cap, gg_count, gg_len, gg_j, gg_image)
    gb_start, gb_b, gb_image = _compact(chunks, gb_cap, gb_count, gb_len, gb_b, gb_image)
    return gg_start, gg_j, gg_image, gb_start, gb_b, gb_image


@njit(cache=True)
def build_lists(position, bead_position, lx, ly, z_lo, z_hi, cutoff):
    """Half lists for grains in any order, points wrapped into the box: each grain pair
    once, in the row of its lower index; no images (for minimum-image users). Built in
    cell order, then numbered back."""
    n = position.shape[0]
    cell_start, order, cell_of = cell_bins(position, lx, ly, z_lo, z_hi, cutoff)
    ordered = np.empty_like(position)
    for m in range(n):
        ordered[m] = position[order[m]]
    one_block = np.array([0, n], np.int64)
    s_start, s_j, _, s_gb_start, s_gb_b, _ = build_cell_ordered(
        ordered, cell_of[order], cell_start, bead_position, lx, ly, z_lo, z_hi, cutoff, one_block, one_block)
    # slot m is grain order[m]: each pair goes to the row of its lower grain number
    gg_start = np.zeros(n + 1, np.int64)
    gb_start = np.zeros(n + 1, np.int64)
    for m in range(n):
        gb_start[order[m] + 1] = s_gb_start[m + 1] - s_gb_start[m]
        for k in range(s_start[m], s_start[m + 1]):
            gg_start[min(order[m], order[s_j[k]]) + 1] += 1
    for i in range(n):
        gg_start[i + 1] += gg_start[i]
        gb_start[i + 1] += gb_start[i]
    fill = gg_start[:-1].copy()
    gg_j = np.empty(gg_start[n], np.int64)
    gb_b = np.empty(gb_start[n], np.int64)
    for m in range(n):
        p = order[m]
        gb_b[gb_start[p]:gb_start[p + 1]] = s_gb_b[s_gb_start[m]:s_gb_start[m + 1]]
        for k in range(s_start[m], s_start[m + 1]):
            q = order[s_j[k]]
            row = min(p, q)
            gg_j[fill[row]] = max(p, q)
            fill[row] += 1
    return gg_start, gg_j, gb_start, gb_b


@njit(cache=True, parallel=True)
def carry_history(old_start, old_partner, old_shear, new_start, new_partner, old_index, partners_are_grains,
                  chunks):
    """Shear history for the new list: each pair's old vector if it was listed, else zero;
    rows in `chunks`, a thread each.

    The grains may have been renumbered: new grain i was old grain old_index[i]. For
    grain-grain lists a pair may then sit only in the other grain's old row: there its
    vector, seen from the other grain, has the opposite sign.
    """
    new_shear = np.zeros((new_partner.shape[0], 3))
    for t in prange(chunks.shape[0] - 1):
        for i in range(chunks[t], chunks[t + 1]):
            oi = old_index[i]
            for k in range(new_start[i], new_start[i + 1]):
                oj = old_index[new_partner[k]] if partners_are_grains else new_partner[k]
                # the pair in old row oi, else (grain partners) in old row oj; searched here,
                # not in a call taking the arrays (contended reference counts)
                m = -1
                sign = 1.0
                for q in range(old_start[oi], old_start[oi + 1]):
                    if old_partner[q] == oj:
                        m = q
                        break
                if m < 0 and partners_are_grains:
                    sign = -1.0
                    for q in range(old_start[oj], old_start[oj + 1]):
                        if old_partner[q] == oi:
                            m = q
                            break
                if m >= 0:
                    new_shear[k, 0] = sign * old_shear[m, 0]
                    new_shear[k, 1] = sign * old_shear[m, 1]
                    new_shear[k, 2] = sign * old_shear[m, 2]
    return new_shear


# The work of a step, in units of about 0.9 ns: fitted to the time of each thread's block
# in the study's box (16 x 16 x 8, phi = 0.5, F = 4e4) over random splits (2 % rms), as a
# slot 2 and a contact 44 more; with blocks that are slabs in y, every block holds the same
# share of contacts among its slots (16 % there), so a slot is charged 2 + 0.16 x 44 = 9 and
# the shear histories need not be read (the slower of two threads is 1.5 % above the other).
GG_SLOT_COST = 9        # a grain-grain slot
GB_SLOT_COST = 12       # a grain-bead slot, in contact or not
GRAIN_COST = 16         # a grain's own work: zeroing, backstops, kicks, drift, rebuild test
# and of a list build, in units of a slot (about 24 ns here): a grain's row costs 3 more
BUILD_GRAIN_COST = 3
# A list build is cut into this many chunks per thread block (each thread takes as many in
# a row): with two threads in the study's box, two chunks took 177 and 316 us (the second
# thread's one chunk ran slow, for no reason we found), eight took 39-47 us each, 178 us in all.
BUILD_CHUNKS_PER_BLOCK = 4


@njit(cache=True)
def _split(cost, n_parts):
    """Bounds of n_parts runs of consecutive items with nearly equal sums of cost."""
    n = cost.shape[0]
    total = 0
    for i in range(n):
        total += cost[i]
    bounds = np.full(n_parts + 1, n, np.int64)
    bounds[0] = 0
    acc = 0
    b = 1
    for i in range(n):
        acc += cost[i]
        while b < n_parts and acc * n_parts >= total * b:
            bounds[b] = i + 1
            b += 1
    return bounds


@njit(cache=True, parallel=True)
def balanced_blocks(gg_start, gb_start, order, n_blocks):
    """For the grains renumbered by `order` (new grain i was old grain order[i]): the
    thread blocks, that split the work of a step into n_blocks nearly equal parts, and the
    chunks that split the work of a list build into BUILD_CHUNKS_PER_BLOCK times as many
    (one block: one chunk). A grain's work is estimated from its rows in the old lists
    (their slots)."""
    n = order.shape[0]
    if n_blocks == 1:
        whole = np.array([0, n], np.int64)
        return whole, whole.copy()
    step_cost = np.full(n, GRAIN_COST, np.int64)
    build_cost = np.full(n, BUILD_GRAIN_COST, np.int64)
    if gg_start.shape[0] == n + 1:
        for i in prange(n):
            o = order[i]
            gg = gg_start[o + 1] - gg_start[o]
            gb = gb_start[o + 1] - gb_start[o]
            step_cost[i] += GG_SLOT_COST * gg + GB_SLOT_COST * gb
            build_cost[i] += gg + gb
    return _split(step_cost, n_blocks), _split(build_cost, BUILD_CHUNKS_PER_BLOCK * n_blocks)


@njit(cache=True)
def cell_bins(position, lx, ly, z_lo, z_hi, cutoff):
    """(cell_start, members, cell_of) of the grains in the list grid: members are the grains
    in the order of their cells (y slowest, then z, x fastest), index order within a cell.
    Numbered so, neighbours sit close in memory and a block of numbers is a slab in y:
    slabs across y (the vorticity direction) cut fewer pairs than slabs in z, where the
    grains pack densest near the bottom plate and each plate's beads would fall to one
    thread (in the study's box, 108 against 136 contacts cut by two blocks)."""
    ncx, ncy, ncz = _cell_grid(lx, ly, z_lo, z_hi, cutoff)
    return _bin(position, lx, ly, z_lo, z_hi, ncx, ncy, ncz)


@njit(cache=True)
def displacement_measures(px, py, pz, rx, ry, rz, dx_plate, lx, ly, z_bot, z_top, reach_bot, reach_top):
    """For one grain at p that was at r at the last build: |dr - u(z_r)|^2, and |dr|^2 if it
    could reach the bottom plate's beads, |dr - dX e_x|^2 if the top plate's (else 0). See
    needs_rebuild."""
    dx = _min_image(px - rx, lx)
    dy = _min_image(py - ry, ly)
    dz = pz - rz
    frac = min(max((rz - z_bot) / (z_top - z_bot), 0.0), 1.0)
    ex = dx - dx_plate * frac
    d2_bot = dx * dx + dy * dy + dz * dz if rz < reach_bot else 0.0
    d2_top = (dx - dx_plate) ** 2 + dy * dy + dz * dz if rz > reach_top else 0.0
    return ex * ex + dy * dy + dz * dz, d2_bot, d2_top


@njit(cache=True)
def rebuild_due(d2_affine, d2_bot, d2_top, dx_error, dx_plate, z_bot, z_top, cutoff, skin):
    """The test of needs_rebuild from the largest displacement measures, when these were
    taken with a plate displacement off by at most dx_error from the true dx_plate."""
    d = np.sqrt(d2_affine) + dx_error
    return (np.sqrt(d2_bot) > skin or np.sqrt(d2_top) + dx_error > skin
            or 2.0 * d + abs(dx_plate) / (z_top - z_bot) * cutoff > skin)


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
    d2 = 0.0
    d2_bot = 0.0
    d2_top = 0.0
    for i in range(position.shape[0]):
        a, b, c = displacement_measures(position[i, 0], position[i, 1], position[i, 2], ref_position[i, 0],
                                        ref_position[i, 1], ref_position[i, 2], dx_plate, lx, ly,
                                        z_bot, z_top, reach_bot, reach_top)
        d2 = max(d2, a)
        d2_bot = max(d2_bot, b)
        d2_top = max(d2_top, c)
    return rebuild_due(d2, d2_bot, d2_top, 0.0, dx_plate, z_bot, z_top, cutoff, skin)
