"""Neighbour lists against brute force, and shear history carried across rebuilds."""
import copy

import numpy as np
import pytest

from conftest import free_model, make_state
from engine.integrate import advance
from engine.neighbours import build_cell_ordered, build_lists, carry_history, cell_bins


def _brute_pairs(pos, beads, lx, ly, cutoff):
    gg, gb = set(), set()
    for i in range(len(pos)):
        d = pos[i] - pos
        d[:, 0] -= lx * np.round(d[:, 0] / lx)
        d[:, 1] -= ly * np.round(d[:, 1] / ly)
        for j in np.nonzero(np.linalg.norm(d, axis=1) < cutoff)[0]:
            if j > i:
                gg.add((i, int(j)))
        d = pos[i] - beads
        d[:, 0] -= lx * np.round(d[:, 0] / lx)
        d[:, 1] -= ly * np.round(d[:, 1] / ly)
        for b in np.nonzero(np.linalg.norm(d, axis=1) < cutoff)[0]:
            gb.add((i, int(b)))
    return gg, gb


def _as_set(start, partner):
    return {(i, int(partner[k])) for i in range(len(start) - 1) for k in range(start[i], start[i + 1])}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_cell_lists_match_brute_force(seed):
    rng = np.random.default_rng(seed)
    lx, ly, z_lo, z_hi, cutoff = 7.3, 5.9, -1.0, 6.0, 1.3
    pos = rng.uniform([0, 0, z_lo - 0.5], [lx, ly, z_hi + 0.5], (300, 3))   # some outside the z grid
    beads = rng.uniform([0, 0, z_lo], [lx, ly, z_lo + 1.0], (80, 3))
    gg_start, gg_j, gb_start, gb_b = build_lists(pos, beads, lx, ly, z_lo, z_hi, cutoff)
    gg, gb = _brute_pairs(pos, beads, lx, ly, cutoff)
    assert _as_set(gg_start, gg_j) == gg
    assert _as_set(gb_start, gb_b) == gb
    assert len(gg_j) == len(gg) and len(gb_b) == len(gb)     # each pair once


def test_blocked_lists_list_pairs_across_blocks_in_both_rows():
    """Rows split into blocks (one per thread): a pair inside a block once, in the row of its
    lower index; a pair across blocks in both rows; every slot's image gives the pair's
    true separation."""
    rng = np.random.default_rng(3)
    lx, ly, z_lo, z_hi, cutoff = 7.3, 5.9, -1.0, 6.0, 1.3
    pos = rng.uniform([0, 0, z_lo], [lx, ly, z_hi], (300, 3))
    beads = rng.uniform([0, 0, z_lo], [lx, ly, z_lo + 1.0], (80, 3))
    cell_start, order, cell_of = cell_bins(pos, lx, ly, z_lo, z_hi, cutoff)
    pos, cell_of = pos[order], cell_of[order]          # grains numbered in cell order
    bounds = np.array([0, 90, 91, 240, 300])
    chunks = np.array([0, 150, 300])             # built in other runs than the blocks
    start, j, image, gb_start, gb_b, gb_image = build_cell_ordered(pos, cell_of, cell_start, beads, lx, ly, z_lo,
                                                                   z_hi, cutoff, bounds, chunks)
    gg, gb = _brute_pairs(pos, beads, lx, ly, cutoff)
    block = np.searchsorted(bounds, np.arange(300), side="right") - 1
    expected = gg | {(q, p) for p, q in gg if block[p] != block[q]}
    assert _as_set(start, j) == expected and len(j) == len(expected)
    assert _as_set(gb_start, gb_b) == gb and len(gb_b) == len(gb)
    rows = np.repeat(np.arange(300), np.diff(start))
    sep = pos[rows, :2] - pos[j, :2] - image
    sep = np.hypot(np.hypot(sep[:, 0], sep[:, 1]), pos[rows, 2] - pos[j, 2])
    assert sep.max() < cutoff
    rows = np.repeat(np.arange(300), np.diff(gb_start))
    sep = pos[rows, :2] - beads[gb_b, :2] - gb_image
    assert np.hypot(np.hypot(sep[:, 0], sep[:, 1]), pos[rows, 2] - beads[gb_b, 2]).max() < cutoff


def test_carry_history_keeps_surviving_pairs_only():
    old_start = np.array([0, 2, 3, 3])
    old_j = np.array([1, 2, 2])
    old_shear = np.array([[1.0, 0, 0], [2.0, 0, 0], [3.0, 0, 0]])
    new_start = np.array([0, 1, 2, 2])
    new_j = np.array([2, 2])          # pair (0, 1) gone, (0, 2) and (1, 2) survive
    new = carry_history(old_start, old_j, old_shear, new_start, new_j, np.arange(3), True, np.array([0, 1, 3]))
    np.testing.assert_array_equal(new[:, 0], [2.0, 3.0])


def test_contact_keeps_history_across_rebuilds():
    """An oblique collision of a pair drifting fast along x: with a tiny skin the lists are
    rebuilt many times during the contact, yet the outcome is bit for bit that of a run with
    no rebuild, which it could not be if a rebuild lost the shear history."""
    def collide(skin):
        model = free_model(lx=40.0, ly=10.0, dt=1e-5, skin=skin)
        drift = 60.0
        state = make_state(model, [[4.0, 5.0, 5.0], [4.99, 5.1, 5.0]],
                           velocity=[[drift + 0.5, 0.0, 0], [drift - 0.5, 0.0, 0]], omega=[[0, 0, 30.0], [0, 0, 0]])
        # the grains overlap slightly from the start (the contact starts at once)
        rebuilds_during_contact = 0
        for _ in range(1000):
            before = state.n_rebuilds
            advance(model, state, 1)
            if state.gg_start[-1] and np.any(state.gg_shear != 0):
                rebuilds_during_contact += state.n_rebuilds - before
        return state, rebuilds_during_contact

    tight, n_tight = collide(skin=0.02)
    loose, n_loose = collide(skin=5.0)
    assert n_tight > 10 and n_loose == 0
    assert loose.by_grain(loose.omega)[1, 2] != 0.0       # only friction (the history) spins grain 1
    np.testing.assert_array_equal(tight.by_grain(tight.velocity), loose.by_grain(loose.velocity))
    np.testing.assert_array_equal(tight.by_grain(tight.omega), loose.by_grain(loose.omega))


def test_carry_history_follows_renumbering_and_flips_sign():
    """Grains 0 and 1 swap numbers: the pair now sits in the other grain's row, and its
    shear vector, seen from the other grain, is reversed."""
    old_start = np.array([0, 1, 1, 1])
    old_j = np.array([1])
    old_shear = np.array([[1.0, -2.0, 3.0]])
    new_start = np.array([0, 1, 1, 1])
    new_j = np.array([1])
    old_index = np.array([1, 0, 2])          # new grain 0 was old grain 1, and so on
    new = carry_history(old_start, old_j, old_shear, new_start, new_j, old_index, True, np.array([0, 1, 3]))
    np.testing.assert_array_equal(new[0], [-1.0, 2.0, -3.0])
    # grain-bead lists: partners are beads, never renumbered, never flipped
    new = carry_history(np.array([0, 0, 1, 1]), np.array([7]), old_shear, np.array([0, 1, 1, 1]),
                        np.array([7]), old_index, False, np.array([0, 1, 3]))
    np.testing.assert_array_equal(new[0], old_shear[0])


def _flowing_state(seed=2):
    from engine.params import Params
    from engine.start import initial_state
    model, state, _ = initial_state(Params(phi=0.6, lx=6.0, ly=6.0, lz=6.0, force=4e3, seed=seed).validate())
    advance(model, state, 300, n_blocks=1)
    return model, state


def test_thread_blocks_change_nothing_but_round_off():
    """The same step split into 1 or 4 thread blocks (shared out among whatever threads
    there are): the same forces to round-off, and after 200 steps the same grains."""
    model, state = _flowing_state()
    one, four = copy.deepcopy(state), copy.deepcopy(state)
    advance(model, one, 1, n_blocks=1)
    advance(model, four, 1, n_blocks=4)
    assert len(four.list_blocks) == 5 and len(one.list_blocks) == 2
    scale = np.abs(one.force).max()
    np.testing.assert_allclose(four.by_grain(four.force), one.by_grain(one.force), rtol=0, atol=1e-12 * scale)
    advance(model, one, 200, n_blocks=1)
    advance(model, four, 200, n_blocks=4)
    np.testing.assert_allclose(four.by_grain(four.position), one.by_grain(one.position), rtol=0, atol=1e-9)


def test_pair_across_blocks_keeps_two_opposite_histories():
    """A pair across thread blocks sits in both grains' rows, each thread advancing its own
    copy of the shear history: the two copies stay exact negatives of each other."""
    model, state = _flowing_state()
    advance(model, state, 200, n_blocks=4)
    rows = np.repeat(np.arange(state.n_grains), np.diff(state.gg_start))
    copies = np.nonzero(state.gg_j < rows)[0]
    touching = 0
    for k in copies:
        i, j = rows[k], state.gg_j[k]
        m = state.gg_start[j] + np.nonzero(state.gg_j[state.gg_start[j]:state.gg_start[j + 1]] == i)[0][0]
        np.testing.assert_array_equal(state.gg_shear[k], -state.gg_shear[m])
        np.testing.assert_array_equal(state.gg_image[k], -state.gg_image[m])
        touching += np.any(state.gg_shear[k] != 0)
    assert len(copies) > 20 and touching > 5


def test_state_from_before_thread_blocks_resumes():
    """A checkpoint written before the lists had thread blocks holds half lists: read as
    one block, and rebuilt for the blocks of the run that resumes it."""
    from engine.state import State
    model, state = _flowing_state()
    arrays = state.to_arrays()
    del arrays["list_blocks"]
    old = State.from_arrays(arrays)
    np.testing.assert_array_equal(old.list_blocks, [0, state.n_grains])
    ref = copy.deepcopy(state)
    advance(model, old, 50, n_blocks=3)
    advance(model, ref, 50, n_blocks=3)
    np.testing.assert_array_equal(old.by_grain(old.position), ref.by_grain(ref.position))


def test_wrap_keeps_positions_below_the_box_length():
    """x + L rounds to L for a tiny negative x (so does Python's %); a position of exactly L
    would be binned into cell 0 without the image that makes cell 0's grains its neighbours."""
    from engine.integrate import _wrap
    assert -1e-17 % 16.0 == 16.0
    assert _wrap(-1e-17, 16.0) == 0.0
    assert _wrap(-0.25, 16.0) == 15.75
    assert _wrap(16.5, 16.0) == 0.5
    assert _wrap(3.0, 16.0) == 3.0
