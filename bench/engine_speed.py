"""Engine speed: grain-steps per second on the study's box, and the cost per step against N.

    python bench/engine_speed.py [--threads 1 2] [--reps 5] [--scaling]

The flowing reference system: 16 x 16 x 8, phi = 0.5, F = 4e4, dt = 1e-4, warmed up
before timing. Medians of --reps repetitions; the machine is shared and noisy.
Also prints the start-up time of a fresh process with an empty Numba cache (first-call
compile) and with the cache warm, and peak memory.
"""
from __future__ import annotations

import argparse
import copy
import os
import resource
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np

from engine.integrate import advance
from engine.params import Params
from engine.start import initial_state


def flowing_state(p: Params, warm_steps: int):
    model, state, _ = initial_state(p.validate())
    advance(model, state, warm_steps)
    return model, state


def time_steps(model, state, steps: int, reps: int, threads: int = 1, warm: int = 200) -> float:
    """Median seconds per step over reps timed runs of `steps` steps, each from a copy of
    `state` (so that every thread count times the same stretch of the flow) after `warm`
    untimed steps on `threads` threads (which also builds the lists for them)."""
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    times = []
    for _ in range(reps):
        s = copy.deepcopy(state)
        advance(model, s, warm)
        t0 = time.perf_counter()
        advance(model, s, steps)
        times.append((time.perf_counter() - t0) / steps)
    numba.set_num_threads(1)
    return float(np.median(times))


def startup_seconds() -> tuple[float, float]:
    """Wall time of a fresh process that imports the engine, prepares a small start and runs
    10 steps: first with an empty Numba cache (compiling everything), then with it warm."""
    code = ("from engine.params import Params; from engine.start import initial_state; "
            "from engine.integrate import advance; m, s, _ = initial_state(Params(phi=0.3, lx=4, ly=4, lz=4)); "
            "advance(m, s, 10)")
    times = []
    with tempfile.TemporaryDirectory() as cache:
        for _ in range(2):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", code], check=True, env={**os.environ, "NUMBA_CACHE_DIR": cache})
            times.append(time.perf_counter() - t0)
    return times[0], times[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--scaling", action="store_true", help="also N = 1e3 ... 1e5 (larger boxes, lz = 8)")
    ap.add_argument("--one-size", type=float, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one_size:
        one_size(args.one_size, args.reps)
        return

    cold, warm = startup_seconds()
    print(f"process start-up (import, small start, 10 steps): {cold:.1f} s with an empty Numba cache "
          f"(first-call compile), {warm:.1f} s with it warm")
    p = Params(phi=0.5, force=4e4)
    model, state = flowing_state(p, 10)
    advance(model, state, 3000)           # warm-up: a flowing state
    print(f"\n16 x 16 x 8, phi = 0.5, F = 4e4, N = {state.n_grains}, v_shear = {state.plate[1]:.1f}")
    # thread counts interleaved rep by rep, so that the machine's slow spells hit them alike
    sec = {nt: [] for nt in args.threads}
    for _ in range(args.reps):
        for nt in args.threads:
            sec[nt].append(time_steps(model, state, args.steps, 1, threads=nt))
    base = np.array(sec[args.threads[0]])
    for nt in args.threads:
        t = float(np.median(sec[nt]))
        print(f"  threads {nt}: {1 / t:9.0f} steps/s  {state.n_grains / t:.3e} grain-steps/s  speed-up "
              f"{np.median(base) / t:.2f} (per rep: {' '.join(f'{r:.2f}' for r in base / np.array(sec[nt]))})")
    numba.set_num_threads(1)
    if args.scaling:
        print("\ncost per step against N (1 thread; phi = 0.5, F = 4e4 x area / 256, lz = 8)")
        print(f"{'N':>8} {'lx':>6} {'us/step':>10} {'ns/grain-step':>14} {'peak RSS MB':>12}")
        for n_target in [1e3, 1e4, 1e5]:
            # each size in a fresh process, so that its peak memory is its own
            row = subprocess.run([sys.executable, __file__, "--one-size", str(n_target), "--reps", str(args.reps)],
                                 check=True, capture_output=True, text=True).stdout
            print(row.rstrip())


def one_size(n_target: float, reps: int) -> None:
    """A row of the cost-against-N table: N grains in a box 8 d tall, 1 thread."""
    lx = float(np.sqrt(n_target * (np.pi / 6) / (0.5 * 8)))
    q = Params(phi=0.5, force=4e4 * lx * lx / 256, lx=lx, ly=lx, lz=8.0)
    model, state = flowing_state(q, 1000)
    steps = max(50, int(2e6 / state.n_grains))
    sec = time_steps(model, state, steps, reps)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"{state.n_grains:8d} {lx:6.1f} {sec * 1e6:10.1f} {sec / state.n_grains * 1e9:14.1f} {rss:12.0f}")

if __name__ == "__main__":
    main()
