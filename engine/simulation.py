"""One sheared run: start, time loop with sampling, checkpoints, and the output file."""
from __future__ import annotations

import os
import signal
import sys
import threading
import time
import warnings
from contextlib import contextmanager

import numba
import numpy as np

from .integrate import advance
from .observables import (accumulate_profiles, contact_stats, kinetic_energy, mean_psi6, structure_factor,
                          translational_kinetic_energy)
from .output import (CheckpointWarning, discard_previous_checkpoint, load_checkpoint, previous_checkpoint,
                     read_checkpoint, save_checkpoint, write_run)
from .params import Params
from .record import Record
from .start import initial_state
from .state import F_GRAINS_ON_PLATE, V_PLATE, X_PLATE, Model, State

K_STUDY = 2.0 * np.pi                                  # S_k at k = (0, 0, 2 pi / d)
KZ_SCAN = 2.0 * np.pi / np.linspace(1.3, 0.7, 121)     # layer spacings 1.3 d ... 0.7 d


def sample(model: Model, state: State, rec: Record, t: float) -> None:
    s = state
    z = s.position[:, 2]
    worst, n_gg, n_gb, n_gw = contact_stats(
        s.position, s.bead_position, s.gg_start, s.gg_j, s.gb_start, s.gb_b, model.lx, model.ly,
        model.wall_lo, model.wall_hi, model.walls, model.radius, model.bead_radius)
    scan = structure_factor(z, KZ_SCAN)
    m = int(np.argmax(scan))
    values = {
        "time": t,
        "v_shear": s.plate[V_PLATE],
        "x_plate": s.plate[X_PLATE],
        "plate_force_grains": s.plate[F_GRAINS_ON_PLATE],
        "S_k": structure_factor(z, np.array([K_STUDY]))[0],
        "S_peak": scan[m],
        "kz_peak": KZ_SCAN[m],
        "psi6": mean_psi6(s.position, model.lx, model.ly),
        "kinetic_energy": kinetic_energy(s.velocity, s.omega, model.mass, model.inertia),
        "translational_kinetic_energy": translational_kinetic_energy(s.velocity, model.mass),
        "max_overlap": worst,
        "contact_number": (2 * n_gg + n_gb + n_gw) / s.n_grains,
    }
    for k, v in values.items():
        rec.series[k].append(float(v))


def _profile_sample(p: Params, model: Model, state: State, rec: Record, t: float, samples_per_window: int):
    if rec.profile_count is None:
        rec.profile_count = np.zeros(p.profile_bins)
        rec.profile_sum_vx = np.zeros(p.profile_bins)
    accumulate_profiles(state.position[:, 2], state.velocity[:, 0], model.wall_lo, model.wall_hi,
                        rec.profile_count, rec.profile_sum_vx)
    rec.profile_samples += 1
    if rec.profile_samples == samples_per_window:
        bin_volume = p.lx * p.ly * (model.wall_hi - model.wall_lo) / p.profile_bins
        rec.profile_time.append(t)
        rec.profile_density.append(rec.profile_count / rec.profile_samples * (np.pi / 6.0) / bin_volume)
        with np.errstate(invalid="ignore", divide="ignore"):
            rec.profile_vx.append(np.where(rec.profile_count > 0, rec.profile_sum_vx / rec.profile_count, np.nan))
        rec.profile_count = np.zeros(p.profile_bins)
        rec.profile_sum_vx = np.zeros(p.profile_bins)
        rec.profile_samples = 0


def _progress(p: Params, quiet: bool, initial: float):
    """A progress bar where stderr is a terminal; elsewhere (a Snakemake log, a batch job's
    output) None, and the run logs a progress line instead (progress_line)."""
    show = not quiet and sys.stderr.isatty()
    if not show:
        return None
    from tqdm import tqdm
    return tqdm(total=p.t_max, initial=initial, unit="t", desc=f"phi={p.phi:g} F={p.force:g} seed={p.seed}",
                bar_format="{desc} {percentage:3.0f}%|{bar}| t={n:.2f}/{total:g} [{elapsed}<{remaining}{postfix}]")


def progress_line(p: Params, t: float, v_shear: float, wall_per_t: float) -> str:
    """One line of a run's progress for a log: where it stands, its pace, the time left."""
    left = (p.t_max - t) * wall_per_t
    return (f"t = {t:g} of {p.t_max:g} ({100 * t / p.t_max:.0f} %), v_shear = {v_shear:.4g}, "
            f"{wall_per_t:.3g} s of wall time per t, about {left / 60:.0f} min left")


def arrested_since(p: Params, rec: Record, n_grains: int) -> float | None:
    """The time from which the run has been arrested, if for at least p.arrest_time: every
    sample since then has |v_shear| < arrest_velocity and the grains' translational kinetic
    energy per grain below arrest_kinetic_energy, and some sample before it did not (a plate
    that has not yet moved, still accelerating from rest, is not arrested). Translational
    only: a grain spinning in place is not flow (one spun for 100 t in a hole of a sparse
    plate, |omega| ~ 8, and kept a jammed run going). None if not, if early stopping is off,
    or at F = 0 (nothing to be arrested from). Read from the record alone, so that a resumed
    or extended run stops where an uninterrupted one does."""
    if p.arrest_time <= 0 or p.force <= 0:
        return None
    v = np.abs(np.asarray(rec.series["v_shear"]))
    ke = np.asarray(rec.series["translational_kinetic_energy"])
    ke = np.where(np.isnan(ke), rec.series["kinetic_energy"], ke)  # samples from before it was recorded
    moving = np.nonzero((v >= p.arrest_velocity) | (ke >= p.arrest_kinetic_energy * n_grains))[0]
    if len(moving) == 0:
        return None
    first_quiet = moving[-1] + 1
    window = int(round(p.arrest_time / (p.steps_per_sample * p.dt)))
    if len(v) - 1 - first_quiet < window:
        return None
    return float(rec.series["time"][first_quiet])


def overlap_exceeded(p: Params, rec: Record) -> str:
    """'' if the last sample's largest overlap is within p.overlap_limit; else what happened.
    Beyond it the run has left the range of a contact law meant for small overlaps (far
    beyond, grains pass through each other)."""
    worst = rec.series["max_overlap"][-1]
    if p.overlap_limit <= 0 or worst <= p.overlap_limit:
        return ""
    return (f"largest overlap {worst:.3g} d at t = {rec.series['time'][-1]:g}, above overlap_limit = "
            f"{p.overlap_limit:g} d: F = {p.force:g} is too large for k_n = {p.k_n:g} (the study keeps "
            f"overlaps below 0.01 d); lower F or raise k_n (and lower dt)")


class Interrupted(RuntimeError):
    """The run was asked to stop (SIGTERM, SIGINT) before its end: its state is in the checkpoint,
    and the same command goes on from there."""

    def __init__(self, message: str, signum: int):
        super().__init__(message)
        self.signum = signum


@contextmanager
def stop_requests():
    """SIGTERM and SIGINT, while in the block, are noted (in the list yielded) instead of
    ending the process, so that the time loop stops at the next sample and saves its state:
    a batch system's time limit or Ctrl-C then loses nothing (SLURM waits 30 s by default
    between SIGTERM and SIGKILL; a sample interval is about a second of wall time). Only the
    main thread may set handlers; elsewhere signals keep their usual effect."""
    asked: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield asked
        return
    note = lambda signum, frame: asked.append(signum)
    previous = {s: signal.signal(s, note) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield asked
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def run(p: Params, out: str, checkpoint: str | None = None, quiet: bool = False, log=None) -> dict:
    """Simulate `p` and write `out` (netCDF). `checkpoint` (default OUT.checkpoint.npz) is
    resumed if it holds this run, at any earlier t_max: a run that ended is continued from its
    end state, which is kept there for that purpose. If it holds this run already taken beyond
    t_max, `out` is written from it as it stands (longer than asked) and it is kept: a shorter
    stage of a campaign then undoes nothing. Returns how the run ended: status ("ok", or
    "overlap_exceeded" with the data up to then), message, stop_reason, t_arrest. Raises
    Interrupted, after saving the checkpoint, if SIGTERM or SIGINT comes in the time loop."""
    p.validate()
    numba.set_num_threads(min(p.threads, numba.config.NUMBA_NUM_THREADS))
    checkpoint = checkpoint or out + ".checkpoint.npz"
    say = log or (lambda msg: None)
    schedule = p.snapshot_schedule()
    loaded = load_checkpoint(checkpoint, p)
    if loaded is not None:
        _, plates, state, rec, start = loaded
        if state.step > p.n_steps:
            t_past = state.step * p.dt
            # the checkpoint, or the previous one where the checkpoint was set aside
            source = checkpoint if os.path.exists(checkpoint) else previous_checkpoint(checkpoint)
            warnings.warn(f"checkpoint {source} holds this run at t = {t_past:g}, beyond t_max = {p.t_max:g}: "
                          f"{out} is written from it as it stands, to t = {t_past:g}, and the checkpoint is kept "
                          f"(remove it to run afresh to t_max)", CheckpointWarning, stacklevel=2)
            return write_run_as_it_stands(*loaded, out)
        model = Model.from_params(p, plates)
        say(f"resuming {out} from {checkpoint} at t = {state.step * p.dt:g}")
    else:
        t0 = time.perf_counter()
        model, state, start = initial_state(p)
        say(f"start: {p.n_grains} grains, {start.relax_iterations} FIRE iterations, "
            f"largest overlap {start.relax_max_overlap:.2e} d ({time.perf_counter() - t0:.1f} s)")
        rec = Record(initial_position=state.wrapped_position(p.lx, p.ly))
        sample(model, state, rec, 0.0)
        _snapshots(p, state, rec, 0.0, schedule)
    samples_per_window = max(1, int(round(p.profile_every / p.sample_every)))
    chunk = p.steps_per_sample
    ckpt_steps = int(round(p.checkpoint_every / p.dt)) if p.checkpoint_every > 0 else 0
    bar = _progress(p, quiet, state.step * p.dt)
    # without a bar, a log line at every checkpoint (or every tenth of the run without them)
    line_steps = ckpt_steps or max(1, p.n_steps // 10)
    t_wall = time.perf_counter()
    steps_at_start = state.step
    last_ckpt = last_line = state.step
    t_arrest = arrested_since(p, rec, state.n_grains)
    overlap = overlap_exceeded(p, rec)
    with stop_requests() as asked:
        while state.step < p.n_steps and t_arrest is None and not overlap and not asked:
            advance(model, state, chunk)
            t = state.step * p.dt
            sample(model, state, rec, t)
            _profile_sample(p, model, state, rec, t, samples_per_window)
            _snapshots(p, state, rec, t, schedule)
            t_arrest = arrested_since(p, rec, state.n_grains)
            overlap = overlap_exceeded(p, rec)
            elapsed = time.perf_counter() - t_wall
            if bar is not None:
                bar.update(chunk * p.dt)
                rate = (state.step - steps_at_start) / max(elapsed, 1e-9)
                bar.set_postfix_str(f"v_shear={state.plate[V_PLATE]:.3g}, {rate:.0f} steps/s")
            elif state.step - last_line >= line_steps and state.step < p.n_steps:
                say(progress_line(p, t, state.plate[V_PLATE], elapsed / ((state.step - steps_at_start) * p.dt)))
                last_line = state.step
            if ckpt_steps and state.step - last_ckpt >= ckpt_steps and state.step < p.n_steps:
                save_checkpoint(checkpoint, p, model, state, rec, start, wall_time=rec.wall_time + elapsed)
                last_ckpt = state.step
    if bar is not None:
        bar.close()
    elapsed = time.perf_counter() - t_wall
    rec.wall_time += elapsed
    steps_done = state.step - steps_at_start
    speed = steps_done / elapsed if elapsed > 0 and steps_done > 0 else float("nan")
    # the end state first: if the run is killed before its output is whole, the same
    # command writes the output from it; and a longer t_max continues from it
    save_checkpoint(checkpoint, p, model, state, rec, start, wall_time=rec.wall_time)
    discard_previous_checkpoint(checkpoint)
    if state.step < p.n_steps and t_arrest is None and not overlap:     # stopped by a signal
        name = signal.Signals(asked[0]).name
        raise Interrupted(f"{name} at t = {state.step * p.dt:g}: the state is saved in {checkpoint}; "
                          f"the same command goes on from there", asked[0])
    stop = _stop_record(overlap, t_arrest, otherwise="t_max")
    write_run(out, p, model, state, rec, start, steps_per_second=speed, stop=stop)
    if overlap:
        say(f"stopped: {overlap}")
    if t_arrest is not None:
        say(f"arrested since t = {t_arrest:g} (|v_shear| < {p.arrest_velocity:g}, kinetic energy per grain "
            f"< {p.arrest_kinetic_energy:g} for {p.arrest_time:g}): stopped at t = {state.step * p.dt:g}")
    say(f"wrote {out}: {steps_done} steps in {elapsed:.1f} s ({speed:.0f} steps/s, "
        f"{speed * p.n_grains:.3g} grain-steps/s), final v_shear = {state.plate[V_PLATE]:.4g}")
    return stop


def _stop_record(overlap: str, t_arrest: float | None, otherwise: str) -> dict:
    """How a run's record ends, for its file: past the overlap limit, arrested, or `otherwise`."""
    return {"status": "overlap_exceeded" if overlap else "ok", "message": overlap,
            "stop_reason": "overlap_limit" if overlap else "arrested" if t_arrest is not None else otherwise,
            "t_arrest": t_arrest if t_arrest is not None else float("nan")}


def write_run_from_checkpoint(checkpoint: str, out: str) -> dict:
    """Write the run file of the run in `checkpoint` as it stands there: a run in progress,
    or one a sweep is extending (Snakemake removes a job's output before the job runs). The
    checkpoint is only read. Returns what `write_run_as_it_stands` does."""
    return write_run_as_it_stands(*read_checkpoint(checkpoint), out)


def write_run_as_it_stands(saved: dict, plates, state: State, rec: Record, start, out: str) -> dict:
    """Write the run file of a checkpoint's run (as `read_checkpoint` gives it) as it stands:
    the file a run with t_max = the checkpoint's time writes, with stop_reason 'checkpoint'
    (unless the run had arrested, or left the model's range, by then). Returns how the record
    ends, as `run` does, and 't', the time reached."""
    t = state.step * float(saved["dt"])
    p = Params.from_dict({**saved, "t_max": t, "snapshot_times": tuple(rec.snapshot_time)}).validate()
    t_arrest = arrested_since(p, rec, state.n_grains)
    overlap = overlap_exceeded(p, rec)
    stop = _stop_record(overlap, t_arrest, otherwise="checkpoint")
    write_run(out, p, Model.from_params(p, plates), state, rec, start, steps_per_second=float("nan"), stop=stop)
    return {**stop, "t": t}


def _snapshots(p: Params, state: State, rec: Record, t: float, schedule: list[float]) -> None:
    """Save positions at the first sample at or after each snapshot time of the schedule
    (taken in order, so the next one due is the one after those taken)."""
    while len(rec.snapshot_time) < len(schedule) and t >= schedule[len(rec.snapshot_time)] - 0.5 * p.dt:
        rec.snapshot_time.append(schedule[len(rec.snapshot_time)])
        rec.snapshot_position.append(state.wrapped_position(p.lx, p.ly))
