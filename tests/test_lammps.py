"""Cross-check against LAMMPS (same model: pair gran/hooke/history), where it is installed."""
import copy

import numpy as np
import pytest

from engine import lammps_peer
from engine.integrate import advance, setup
from engine.params import Params
from engine.start import initial_state
from engine.state import V_PLATE

OK, WHY = lammps_peer.available()
pytestmark = pytest.mark.skipif(not OK, reason=WHY)


def test_forces_and_trajectory_agree_with_lammps():
    p = Params(phi=0.55, force=1e4, lx=8, ly=8, lz=8).validate()
    model, state, _ = initial_state(p)
    advance(model, state, 300)            # flowing, grains touching plates and walls
    state.gg_shear[:] = 0.0               # one shared state: LAMMPS cannot read our history
    state.gb_shear[:] = 0.0
    setup(model, state)
    ours = copy.deepcopy(state)
    lmp = lammps_peer.LammpsRun(model, ours)
    f0 = lmp.setup_forces()
    scale = np.abs(ours.force).max()
    assert np.abs(f0 - ours.force).max() < 1e-8 * scale
    lmp.first_run(1)
    advance(model, ours, 1)               # first step: shear history starts, Coulomb cap applies
    assert np.abs(lmp.grain_forces() - ours.force).max() < 1e-8 * scale
    lmp.run(49)
    advance(model, ours, 49)
    assert np.abs(lmp.grain_forces() - ours.force).max() < 1e-8 * scale
    assert lmp.plate_velocity() == pytest.approx(ours.plate[V_PLATE], rel=1e-9)
    assert np.count_nonzero(ours.gg_shear) > 0 and np.count_nonzero(ours.gb_shear) > 0
    lmp.close()
