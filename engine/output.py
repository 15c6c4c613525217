"""The run's netCDF file and its checkpoints. Both are written to a temporary
name and renamed when whole, so a killed run never leaves a partial file."""
from __future__ import annotations

import dataclasses
import datetime
import json
import os
import subprocess
import warnings

import numpy as np
import xarray as xr

from . import __version__
from .geometry import Plates
from .start import StartInfo
from .params import Params
from .record import SERIES, Record
from .state import V_PLATE, X_PLATE, Model, State


def source_revision() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        rev = subprocess.run(["git", "-C", here, "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return (rev + ("-dirty" if dirty else "")) if rev else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _replace_atomically(path: str, write) -> None:
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _param_attrs(p: Params) -> dict:
    """Every parameter as a netCDF attribute (tuples as float arrays)."""
    attrs = p.as_attrs()
    attrs["snapshot_times"] = np.asarray(p.snapshot_times, float)
    return attrs


def build_dataset(p: Params, model: Model, state: State, rec, start, steps_per_second: float,
                  stop: dict) -> xr.Dataset:
    series = {k: np.asarray(v) for k, v in rec.series.items()}
    data = {name: ("time", series[name], {"units": unit, "long_name": long})
            for name, (unit, long) in SERIES.items()}
    nbins = p.profile_bins
    z_edges = np.linspace(model.wall_lo, model.wall_hi, nbins + 1)
    prof_shape = (len(rec.profile_time), nbins)
    data["profile_vx"] = (("profile_time", "z"), np.asarray(rec.profile_vx).reshape(prof_shape),
                          {"units": "d / t", "long_name": "mean grain v_x in each z bin over the window ending at profile_time"})
    data["profile_density"] = (("profile_time", "z"), np.asarray(rec.profile_density).reshape(prof_shape),
                               {"units": "1", "long_name": "local packing fraction in each z bin over the window"})
    n = state.n_grains
    snap = np.asarray(rec.snapshot_position).reshape(len(rec.snapshot_time), n, 3)
    data["snapshot_position"] = (("snapshot_time", "grain", "xyz"), snap, {"units": "d", "long_name": "grain positions"})
    data["grain_position_initial"] = (("grain", "xyz"), rec.initial_position,
                                      {"units": "d", "long_name": "relaxed grain positions at t = 0 (velocities zero)"})
    data["bottom_bead_position"] = (("bottom_bead", "xyz"), model.plates.bottom, {"units": "d"})
    data["top_bead_position_initial"] = (("top_bead", "xyz"), model.plates.top_base,
                                         {"units": "d", "long_name": "top plate beads at x_plate = 0"})
    data["grain_position_final"] = (("grain", "xyz"), state.wrapped_position(p.lx, p.ly), {"units": "d"})
    data["grain_velocity_final"] = (("grain", "xyz"), state.by_grain(state.velocity), {"units": "d / t"})
    data["grain_omega_final"] = (("grain", "xyz"), state.by_grain(state.omega), {"units": "1 / t"})
    coords = {
        "time": ("time", series["time"], {"units": "t", "long_name": "simulated time (end of a full step)"}),
        "profile_time": ("profile_time", np.asarray(rec.profile_time, float), {"units": "t"}),
        "z": ("z", 0.5 * (z_edges[1:] + z_edges[:-1]), {"units": "d", "long_name": "bin centre height"}),
        "snapshot_time": ("snapshot_time", np.asarray(rec.snapshot_time, float), {"units": "t"}),
        "xyz": ("xyz", np.array(["x", "y", "z"])),
    }
    attrs = _param_attrs(p)
    attrs.update({
        "title": "Sheared granular suspension between rough plates at constant force",
        "model": "Silbert L3 Hookean contacts with shear history (see docs/model.md)",
        "units": "grain diameter d = 1, grain mass m = 1, time t as in docs/model.md",
        "phi_prime": p.phi_prime,
        "n_grains": p.n_grains,
        "n_beads_per_plate": p.n_beads_per_plate,
        "shear_stress": p.shear_stress,
        "study_force": p.study_force,
        "status": stop["status"],
        "message": stop["message"],
        "stop_reason": stop["stop_reason"],
        "t_arrest": stop["t_arrest"],
        "t_end": state.step * p.dt,
        "collision_time": p.collision_time,
        "wall_lo": model.wall_lo,
        "wall_hi": model.wall_hi,
        "x_plate_final": float(state.plate[X_PLATE]),
        "v_plate_final": float(state.plate[V_PLATE]),
        "relax_iterations": start.relax_iterations,
        "relax_max_overlap": start.relax_max_overlap,
        "relaxed_without_beads_first": int(start.relaxed_without_beads_first),
        "n_steps": state.step,
        "n_list_rebuilds": state.n_rebuilds,
        "engine_version": __version__,
        "source_revision": source_revision(),
        "wall_time_s": rec.wall_time,
        "steps_per_second": steps_per_second,
        "grain_steps_per_second": steps_per_second * p.n_grains,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    })
    return xr.Dataset(data, coords=coords, attrs=attrs)


def write_run(path: str, p: Params, model: Model, state: State, rec, start, steps_per_second: float,
              stop: dict) -> None:
    ds = build_dataset(p, model, state, rec, start, steps_per_second, stop)
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    _replace_atomically(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4"))


def write_failure(path: str, p: Params, status: str, message: str) -> None:
    """A run that could not be done, as a file: the merge reports it instead of stopping."""
    attrs = _param_attrs(p)
    attrs.update({"status": status, "message": message, "n_grains": p.n_grains, "phi_prime": p.phi_prime,
                  "engine_version": __version__, "source_revision": source_revision()})
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    _replace_atomically(path, lambda tmp: xr.Dataset(attrs=attrs).to_netcdf(tmp, engine="netcdf4"))


# ----- checkpoints ---------------------------------------------------------------
# A checkpoint is the state and record of a run at one step. The last one, at the run's
# end, is kept: raising t_max continues from it (the same samples as one longer run).

# parameters that may change between a checkpoint and its resumption (snapshot_times: as long
# as the snapshots already taken stay the same, checked in load_checkpoint)
RESUMABLE_CHANGES = ("t_max", "checkpoint_every", "threads", "snapshot_times")


class CheckpointWarning(UserWarning):
    """A checkpoint could not be used and was set aside under another name."""


class CheckpointScheduleError(ValueError):
    """A checkpoint holds this run, but took snapshots other than the schedule asks for up to
    its time: neither extended (its file would not be the one a single run gives) nor set
    aside (its hours of work would be run again), it stops the run before any work."""


def previous_checkpoint(path: str) -> str:
    return path + ".prev"


def _resumable_params(p: Params) -> dict:
    d = p.as_attrs()
    for k in RESUMABLE_CHANGES:
        d.pop(k)
    return d


def save_checkpoint(path: str, p: Params, model: Model, state: State, rec, start, wall_time: float) -> None:
    """Write the checkpoint whole under a temporary name, then make it current; the one it
    replaces is kept as `previous_checkpoint(path)` until the next is whole."""
    arrays = {f"state.{k}": v for k, v in state.to_arrays().items()}
    arrays["plates.bottom"] = model.plates.bottom
    arrays["plates.top_base"] = model.plates.top_base
    for k, v in rec.series.items():
        arrays[f"series.{k}"] = np.asarray(v, float)
    nb = p.profile_bins
    n = state.n_grains
    arrays["profile_time"] = np.asarray(rec.profile_time, float)
    arrays["profile_density"] = np.asarray(rec.profile_density).reshape(-1, nb)
    arrays["profile_vx"] = np.asarray(rec.profile_vx).reshape(-1, nb)
    arrays["profile_count"] = rec.profile_count if rec.profile_count is not None else np.zeros(nb)
    arrays["profile_sum_vx"] = rec.profile_sum_vx if rec.profile_sum_vx is not None else np.zeros(nb)
    arrays["snapshot_time"] = np.asarray(rec.snapshot_time, float)
    arrays["snapshot_position"] = np.asarray(rec.snapshot_position).reshape(-1, n, 3)
    arrays["initial_position"] = rec.initial_position
    meta = {"params": _resumable_params(p), "profile_samples": rec.profile_samples, "wall_time": wall_time,
            "start": dataclasses.asdict(start), "engine_version": __version__}
    arrays["meta"] = np.array(json.dumps(meta))
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)

    def write(tmp):
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)     # half the size (0.65 MB for 2400 grains), 0.08 s
            fh.flush()
            os.fsync(fh.fileno())
        if os.path.exists(path):
            os.replace(path, previous_checkpoint(path))
    _replace_atomically(path, write)


def _set_aside(path: str, why: str) -> str:
    """Rename an unusable checkpoint out of the way (never delete: it may be wanted) and warn."""
    k = 1
    while os.path.exists(f"{path}.unusable{k}"):
        k += 1
    aside = f"{path}.unusable{k}"
    os.replace(path, aside)
    warnings.warn(f"checkpoint {path} {why}; set aside as {aside}", CheckpointWarning, stacklevel=3)
    return aside


def read_checkpoint(path: str):
    with np.load(path) as z:
        meta = json.loads(str(z["meta"]))
        state = State.from_arrays({k[len("state."):]: z[k] for k in z.files if k.startswith("state.")})
        plates = Plates(bottom=z["plates.bottom"], top_base=z["plates.top_base"])
        rec = Record()
        rec.series = {k[len("series."):]: list(z[k]) for k in z.files if k.startswith("series.")}
        n = len(rec.series["time"])
        for name in SERIES:     # a series added since the checkpoint was saved: unknown (NaN) until now
            rec.series.setdefault(name, [float("nan")] * n)
        rec.profile_time = list(z["profile_time"])
        rec.profile_density = list(z["profile_density"])
        rec.profile_vx = list(z["profile_vx"])
        rec.profile_count = z["profile_count"].copy()
        rec.profile_sum_vx = z["profile_sum_vx"].copy()
        rec.profile_samples = int(meta["profile_samples"])
        rec.snapshot_time = list(z["snapshot_time"])
        rec.snapshot_position = list(z["snapshot_position"])
        rec.initial_position = z["initial_position"].copy()
        rec.wall_time = float(meta["wall_time"])
    saved = meta["params"]
    if isinstance(saved, str):          # checkpoints before 2026-12-15 kept the parameters as one string
        saved = json.loads(saved)
    return saved, plates, state, rec, StartInfo(**meta["start"])


def _params_differ(saved: dict, p: Params) -> list[str]:
    """The parameters (other than those a run may change as it goes) where a checkpoint's run and `p` differ."""
    now = _resumable_params(p)
    saved = {**_resumable_params(Params()), **saved}     # a parameter added since it was saved: its default
    return [f"{k} = {saved.get(k)!r} there, {now.get(k)!r} here" for k in sorted(set(saved) | set(now))
            if saved.get(k) != now.get(k)]


def _why_not_resumable(saved: dict, p: Params) -> str | None:
    """None if the checkpoint belongs to run `p`; else what differs."""
    differ = _params_differ(saved, p)
    return "belongs to a run with other parameters (" + "; ".join(differ) + ")" if differ else None


def _check_snapshot_schedule(path: str, p: Params, state: State, rec) -> None:
    """Raise CheckpointScheduleError if the checkpoint of run `p` at `path` took other
    snapshots than p's schedule up to its time, naming the snapshot_times that take it on."""
    if state.step > p.n_steps:      # run `p` taken further: read as it stands, its snapshots included
        return
    t_now = state.step * p.dt
    schedule = p.snapshot_schedule()
    due = [t for t in schedule if t <= t_now + 0.5 * p.dt]   # as simulation._snapshots
    taken = [float(t) for t in rec.snapshot_time]
    if due != taken:
        ahead = [t for t in schedule if t > t_now + 0.5 * p.dt]
        raise CheckpointScheduleError(
            f"checkpoint {path} holds this run at t = {t_now:g} with snapshots at t = {_times(taken)}, where "
            f"snapshot_times asks for {_times(due)} up to then: give snapshot_times = {_times(taken + ahead)} "
            f"to take it on, or move the checkpoint aside to run afresh")


def _times(ts) -> str:
    return "[" + ", ".join(f"{t:g}" for t in ts) + "]"


def load_checkpoint(path: str, p: Params):
    """What `read_checkpoint` gives (saved parameters, plates, state, record, start) for run
    `p`, from `path` or from the previous checkpoint beside it; or None. The state may be
    beyond p.t_max (the run was taken further): the caller decides. A checkpoint that cannot
    be read, or that belongs to another run, is set aside with a CheckpointWarning (the run
    then starts afresh). One of this run whose snapshots differ from the schedule stops it
    (CheckpointScheduleError): setting it aside would run its whole length again."""
    for candidate in (path, previous_checkpoint(path)):
        if not os.path.exists(candidate):
            continue
        try:
            loaded = read_checkpoint(candidate)
        except Exception as e:      # truncated, empty, garbage, or of another format
            _set_aside(candidate, f"cannot be read ({type(e).__name__}: {e})")
            continue
        saved, _, state, rec, _ = loaded
        why = _why_not_resumable(saved, p)
        if why:
            _set_aside(candidate, why)
            continue
        _check_snapshot_schedule(candidate, p, state, rec)
        return loaded
    return None


def discard_previous_checkpoint(path: str) -> None:
    if os.path.exists(previous_checkpoint(path)):
        os.remove(previous_checkpoint(path))
