"""Command line: `python -m engine run --phi 0.6 --force 4e4 --seed 1 --t-max 100 --out run.nc`.

Every Params field is an option (`--t-max` for t_max); `--help` lists them with units and defaults.
`python -m engine compile` fills the Numba cache (a tiny run): the sweep does this once
before its jobs, so that they do not all compile at once (numba/numba#10128: processes that
compile the same parallel functions at the same time can leave a cache that crashes).
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys

from .params import ParameterError, Params, box_force
from .readings import READINGS
from .start import PackingError


def _option(name: str) -> str:
    return "--" + name.replace("_", "-")


def _add_param_options(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("model and run parameters (units: d = grain diameter, m = grain mass, t = time)")
    for f in dataclasses.fields(Params):
        unit = f.metadata.get("unit", "")
        unit_txt = f" [{unit}]" if unit and unit != "1" else ""
        help_txt = f"{f.metadata.get('help', '')}{unit_txt}"     # the formatter adds the default
        if f.name == "force":       # None: not given (--stress or --study-force may give it)
            g.add_argument(_option(f.name), type=float, default=None, help=help_txt + f" (default: {f.default:g})")
        elif f.name == "snapshot_times":
            g.add_argument(_option(f.name), type=float, nargs="*", default=(), metavar="T", help=help_txt)
        elif f.name == "start":
            g.add_argument(_option(f.name), choices=["disordered", "ordered"], default=f.default, help=help_txt)
        elif f.name == "reading":
            g.add_argument(_option(f.name), choices=list(READINGS), default=f.default, help=help_txt)
        else:
            g.add_argument(_option(f.name), type=type(f.default), default=f.default, help=help_txt)


def params_from_args(args: argparse.Namespace) -> Params:
    """Params from the options; the force from --force, --stress or --study-force (one at most)."""
    kw = {f.name: getattr(args, f.name) for f in dataclasses.fields(Params)}
    kw["snapshot_times"] = tuple(kw["snapshot_times"])
    given = [name for name in ("force", "stress", "study_force") if getattr(args, name) is not None]
    if len(given) > 1:
        raise ParameterError(f"give one of --force, --stress, --study-force, not {' and '.join(given)}")
    area = args.lx * args.ly
    if args.stress is not None:
        kw["force"] = args.stress * area
    elif args.study_force is not None:
        kw["force"] = box_force(args.study_force, area)
    elif args.force is None:
        kw["force"] = Params.force
    return Params(**kw)


class _DefaultsFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Each option's default once, and none for options without one (None, or a flag)."""
    def _get_help_string(self, action):
        if action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m engine", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="simulate one (phi, F, seed) cell and write one netCDF file",
                         formatter_class=_DefaultsFormatter)
    run.add_argument("--out", required=True, help="output netCDF file (written whole, under a temporary name first)")
    run.add_argument("--checkpoint", default=None,
                     help="checkpoint file (default: OUT.checkpoint.npz); an existing one for the same run is resumed, "
                          "or, if it is already beyond --t-max, written out as it stands")
    run.add_argument("--quiet", action="store_true", help="no progress bar or messages")
    run.add_argument("--record-failure", action="store_true",
                     help="if the start cannot be packed, write OUT with status='unpackable' and exit 0; if the "
                          "run leaves the model's range (overlap_limit), exit 0 too (its file says "
                          "status='overlap_exceeded' in any case): for sweeps, where the merge reports the cell")
    _add_param_options(run)
    parser.run_parser = run
    run.add_argument("--stress", type=float, default=None,
                     help="shear stress sigma = F / (lx ly) [m / (d t^2)], instead of --force")
    run.add_argument("--study-force", type=float, default=None,
                     help="the force on the study's 16 x 16 plate at the wanted stress [m d / t^2], instead of "
                          "--force: F = study_force lx ly / 256")
    export = sub.add_parser("export", help="write a run's snapshots for a viewer (OVITO, ASE)",
                            formatter_class=_DefaultsFormatter)
    export.add_argument("run_file", metavar="RUN.nc", help="a run file of `python -m engine run`")
    export.add_argument("--format", choices=["extxyz"], default="extxyz",
                        help="extended XYZ: one frame per snapshot, grains and plate beads as two species")
    export.add_argument("--out", default=None, help="output file (default: RUN.xyz beside the run file)")
    summ = sub.add_parser("summarise", help="one line per run file: regime, time reached, ordering time, "
                                            "v_shear before and after, order, layering (as the sweep's merge)",
                          formatter_class=_DefaultsFormatter)
    summ.add_argument("run_files", nargs="+", metavar="RUN.nc",
                      help="run files; a checkpoint (.npz) is read as the run where it stands (from-checkpoint)")
    summ.add_argument("--order-psi6", type=float, default=0.65, help="ordered: psi6 above this (regimes.order_psi6)")
    summ.add_argument("--smooth", type=int, default=20, help="samples in psi6's running mean (regimes.smooth)")
    summ.add_argument("--jam-velocity", type=float, default=0.05, help="jammed: |v_shear| below this [d/t]")
    summ.add_argument("--csv", default=None, help="also write the table to this CSV file")
    peek = sub.add_parser("from-checkpoint", help="write the run file of a run from its checkpoint, as it stands "
                                                  "there (a run in progress, or one a sweep is extending)",
                          formatter_class=_DefaultsFormatter)
    peek.add_argument("checkpoint", metavar="CHECKPOINT.npz", help="a run's checkpoint (only read)")
    peek.add_argument("--out", required=True, help="the run file to write (netCDF)")
    sub.add_parser("compile", help="compile the engine into the Numba cache with a tiny run (about 30 s the first "
                                   "time, 1 s when the cache is warm)")
    return parser


def compile_engine() -> None:
    """A tiny run through every kernel a sweep job uses (compiled once, for any thread count)."""
    import tempfile

    from .simulation import run
    p = Params(phi=0.3, lx=4.0, ly=4.0, lz=4.0, t_max=0.02, sample_every=0.01, profile_every=0.01,
               checkpoint_every=0.01, snapshot_times=(0.01,)).validate()
    with tempfile.TemporaryDirectory() as tmp:
        run(p, os.path.join(tmp, "compile.nc"), quiet=True)


def export_run(run_file: str, out: str | None) -> int:
    import xarray as xr

    from .export import write_extxyz
    try:
        run = xr.load_dataset(run_file)
    except (OSError, ValueError) as e:
        print(f"error: cannot read {run_file}: {e}", file=sys.stderr)
        return 2
    if "snapshot_position" not in run:
        print(f"error: {run_file} has no snapshots (status = {run.attrs.get('status', '?')!r})", file=sys.stderr)
        return 2
    out = out or os.path.splitext(run_file)[0] + ".xyz"
    n = write_extxyz(run, out)
    print(f"wrote {out}: {n} frames", file=sys.stderr)
    return 0


PLATE_VALUES = ("plate_height", "plate_area_fraction", "plate_jitter")


def _run_or_checkpoint(path: str):
    """The run file at `path`, or the run as it stands in the checkpoint at `path` (.npz)."""
    import tempfile

    import xarray as xr
    if not path.endswith(".npz"):
        return xr.load_dataset(path)
    from .simulation import write_run_from_checkpoint
    with tempfile.TemporaryDirectory() as tmp:
        write_run_from_checkpoint(path, os.path.join(tmp, "run.nc"))
        return xr.load_dataset(os.path.join(tmp, "run.nc"))


def summarise_runs(args) -> int:
    import pandas as pd
    import xarray as xr

    from .analysis.merge import RUN_COLUMNS_SHOWN, run_table, summarise_run
    from .analysis.regimes import Thresholds
    th = Thresholds(order_psi6=args.order_psi6, smooth=args.smooth, jam_velocity=args.jam_velocity)
    tables = []
    for path in args.run_files:
        try:
            ds = _run_or_checkpoint(path)
        except (OSError, ValueError, KeyError) as e:
            print(f"error: cannot read {path}: {e}", file=sys.stderr)
            return 2
        a = ds.attrs
        cell = dict(start=a["start"], phi=a["phi"], force=a["force"], seed=a["seed"])
        plate_area = a["lx"] * a["ly"]
        s, _ = summarise_run(path, cell, th, plate_area=plate_area, ds=ds)
        # the plates as run: a reading's values, or others given beside it
        plates = {k: a.get(k, math.nan) for k in PLATE_VALUES}
        tables.append(run_table([s], plate_area).assign(reading=a.get("reading", ""), **plates))
    table = pd.concat(tables, ignore_index=True)
    with pd.option_context("display.width", 250, "display.max_columns", 40):
        print(table[["path", "reading", *PLATE_VALUES, *RUN_COLUMNS_SHOWN]].round(4).to_string(index=False))
    if args.csv:
        table.round(5).to_csv(args.csv, index=False)
    return 0


def run_file_from_checkpoint(checkpoint: str, out: str) -> int:
    from .simulation import write_run_from_checkpoint
    try:
        done = write_run_from_checkpoint(checkpoint, out)
    except (OSError, ValueError, KeyError) as e:
        print(f"error: cannot read {checkpoint} as a run's checkpoint: {type(e).__name__}: {e}", file=sys.stderr)
        return 2
    print(f"wrote {out}: the run at t = {done['t']:g} (stop_reason = {done['stop_reason']!r})", file=sys.stderr)
    return 0


def show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings as one line a user reads (a set-aside checkpoint, say), without the source
    line (installed by `python -m engine` only, so that callers keep Python's handling)."""
    print(f"warning: {message}", file=sys.stderr)


def parse_args(argv=None) -> argparse.Namespace:
    """The options; with `--reading NAME`, the plate options not given default to that reading's."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "reading", "default") != "default":
        parser.run_parser.set_defaults(**READINGS[args.reading])
        args = parser.parse_args(argv)
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.command == "compile":
        compile_engine()
        return 0
    if args.command == "export":
        return export_run(args.run_file, args.out)
    if args.command == "summarise":
        return summarise_runs(args)
    if args.command == "from-checkpoint":
        return run_file_from_checkpoint(args.checkpoint, args.out)
    if args.command == "run":
        from .output import CheckpointScheduleError
        from .simulation import Interrupted, run
        try:
            p = params_from_args(args).validate()
        except ParameterError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        log = None if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
        try:
            stop = run(p, args.out, checkpoint=args.checkpoint, quiet=args.quiet, log=log)
            if stop["status"] != "ok":          # the file says so too, with the data up to then
                print(f"error: {stop['message']} ({args.out} has status = {stop['status']!r})", file=sys.stderr)
                return 0 if args.record_failure else 4
        except Interrupted as e:
            print(f"stopped: {e}", file=sys.stderr)
            return 128 + e.signum                 # the shell's code for a process ended by that signal
        except CheckpointScheduleError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        except PackingError as e:
            print(f"error: {e}", file=sys.stderr)
            if args.record_failure:
                from .output import write_failure
                write_failure(args.out, p, "unpackable", str(e))
                return 0
            return 3
    return 0
