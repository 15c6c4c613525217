"""Our engine against LAMMPS on the same system, side by side in one run.

    python bench/lammps_compare.py [--reps 5] [--steps 2000] [--threads 1 2]

Same initial configuration for both (16 x 16 x 8, phi = 0.5, the default plates,
F = 4e4: our relaxed start, sheared 3000 steps into flow, shear history cleared so
that both codes start from one state). Prints:
- the force check: forces on every grain after the first step, ours against LAMMPS's;
- steps per second of each code, 1 and 2 threads (LAMMPS with OPENMP), medians of
  --reps timed runs after a warm-up, and their ratio;
- the mean v_shear of each over a short run, with block-averaged standard errors.
Needs `pip install lammps mpich`.
"""
from __future__ import annotations

import argparse
import copy
import sys
import time

import numba
import numpy as np

from engine.analysis.stationarity import mean_and_sem
from engine.integrate import advance, setup
from engine.lammps_peer import LammpsRun, available
from engine.params import Params
from engine.start import initial_state
from engine.state import V_PLATE


def shared_state(warm_steps=3000):
    p = Params(phi=0.5, force=4e4).validate()
    model, state, _ = initial_state(p)
    advance(model, state, warm_steps)
    state.gg_shear[:] = 0.0
    state.gb_shear[:] = 0.0
    setup(model, state)
    return model, state


def force_check(model, state) -> float:
    ours = copy.deepcopy(state)
    lmp = LammpsRun(model, ours)
    lmp.setup_forces()
    lmp.first_run(1)
    advance(model, ours, 1)
    f = lmp.grain_forces()
    lmp.close()
    return float(np.abs(f - ours.force).max() / np.abs(ours.force).max())


def time_ours(model, state, threads, steps, reps, warm=500):
    s = copy.deepcopy(state)
    numba.set_num_threads(threads)
    advance(model, s, warm)
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        advance(model, s, steps)
        times.append(time.perf_counter() - t0)
    numba.set_num_threads(1)
    return steps / float(np.median(times))


def time_lammps(model, state, threads, steps, reps, warm=500):
    lmp = LammpsRun(model, copy.deepcopy(state), threads=threads)
    lmp.first_run(warm)
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        lmp.run(steps)
        times.append(time.perf_counter() - t0)
    lmp.close()
    return steps / float(np.median(times))


def v_shear_series(model, state, total, every, code):
    s = copy.deepcopy(state)
    v = []
    if code == "lammps":
        lmp = LammpsRun(model, s)
        lmp.first_run(0)
        for _ in range(total // every):
            lmp.run(every)
            v.append(lmp.plate_velocity())
        lmp.close()
    else:
        for _ in range(total // every):
            advance(model, s, every)
            v.append(s.plate[V_PLATE])
    return np.array(v)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--flow-steps", type=int, default=20000, help="length of the v_shear comparison")
    args = ap.parse_args(argv)
    ok, why = available()
    if not ok:
        print(f"skipped: {why}")
        return 1
    model, state = shared_state()
    print(f"system: 16 x 16 x 8, phi = 0.5, N = {state.n_grains}, F = 4e4, dt = {model.dt:g}, "
          f"v_shear at start = {state.plate[V_PLATE]:.2f}")
    print(f"force check after one step: max |f_ours - f_lammps| / max |f| = {force_check(model, state):.2e}")
    print(f"\n{'threads':>7} {'ours steps/s':>13} {'LAMMPS steps/s':>15} {'ratio':>7}")
    for nt in args.threads:
        ours = time_ours(model, state, nt, args.steps, args.reps)
        lmp = time_lammps(model, state, nt, args.steps, args.reps)
        print(f"{nt:7d} {ours:13.0f} {lmp:15.0f} {ours / lmp:7.2f}", flush=True)
    every = 100
    vo = v_shear_series(model, state, args.flow_steps, every, "ours")
    vl = v_shear_series(model, state, args.flow_steps, every, "lammps")
    half = len(vo) // 2
    mo, eo, _ = mean_and_sem(vo[half:])       # errors from the statistical inefficiency (pymbar)
    ml, el, _ = mean_and_sem(vl[half:])
    t = args.flow_steps * model.dt
    print(f"\nmean v_shear over t in [{t / 2:g}, {t:g}] past the shared state: ours {mo:.3f} ± {eo:.3f}, "
          f"LAMMPS {ml:.3f} ± {el:.3f}; difference {abs(mo - ml) / np.hypot(eo, el):.1f} sigma")
    return 0


if __name__ == "__main__":
    sys.exit(main())
