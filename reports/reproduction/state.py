"""Carry a campaign's runs from one session's machine to the next.

A campaign outlives the machine it runs on: a session's working directories are gone at the
next. What a campaign needs to go on is each run's end state, its last checkpoint (which also
holds the run's whole record, so the run file can be written from it): `save` copies those into
a directory kept in git, `restore` copies them into a fresh working copy, where the campaign's
`snakemake` command then writes every run file again and extends each run from where it stood.

    python reports/reproduction/state.py save CAMPAIGN_DIR STATE_DIR
    python reports/reproduction/state.py restore STATE_DIR CAMPAIGN_DIR
    python reports/reproduction/state.py status DIR [T_MAX]

`status` lists each run of a campaign or state directory that has a checkpoint (a run not
started has none, and is not counted): the time it reached, whether it
arrested (then it is done at any t_max), the wall time it took per unit t, and, for a stage
ending at T_MAX, the core-hours left to it at that pace.

Both sides keep the pipeline's layout (results/checkpoints/START/NAME.npz), so draw.py reads
a state directory as it reads a campaign. A checkpoint is copied only over one at an earlier
time: progress is never overwritten. Checkpoints are stored compressed (np.savez_compressed,
about 0.65 MB a run in the study's box).
"""
import glob
import os
import shutil
import sys
import zipfile

import numpy as np

CHECKPOINTS = os.path.join("results", "checkpoints")


def checkpoints(root: str) -> dict[str, str]:
    """{START/NAME.npz: path} of the end-state checkpoints under `root` (not the .prev ones)."""
    paths = glob.glob(os.path.join(root, CHECKPOINTS, "*", "*.npz"))
    return {os.path.relpath(p, os.path.join(root, CHECKPOINTS)): p for p in sorted(paths)}


def step(path: str) -> int:
    with np.load(path) as z:
        return int(z["state.step"])


def compressed(path: str) -> bool:
    with zipfile.ZipFile(path) as z:
        return all(info.compress_type != zipfile.ZIP_STORED for info in z.infolist())


def copy(src: str, dst: str) -> None:
    """Copy a checkpoint, compressed, through a temporary name."""
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    tmp = dst + ".tmp"
    if compressed(src):
        shutil.copyfile(src, tmp)
    else:
        with np.load(src) as z, open(tmp, "wb") as fh:
            np.savez_compressed(fh, **{k: z[k] for k in z.files})
    os.replace(tmp, dst)


def carry(src_root: str, dst_root: str) -> None:
    for rel, src in checkpoints(src_root).items():
        dst = os.path.join(dst_root, CHECKPOINTS, rel)
        here = step(src)
        there = step(dst) if os.path.exists(dst) else None
        if there is not None and there >= here:
            print(f"kept      {rel}: there already at step {there} (here {here})")
            continue
        copy(src, dst)
        print(f"copied    {rel}: step {here}")


def status(root: str, t_max: float | None) -> None:
    from engine.output import read_checkpoint
    from engine.params import Params
    from engine.simulation import arrested_since
    left = 0.0
    print(f"{'run':44s} {'t':>7s} {'arrested':>9s} {'wall s/t':>9s}" + (f" {'core-h left':>11s}" if t_max else ""))
    for rel, path in checkpoints(root).items():
        saved, _, state, rec, _ = read_checkpoint(path)
        t = state.step * float(saved["dt"])
        t_arrest = arrested_since(Params.from_dict({**saved, "t_max": max(t, 1e-9)}), rec, state.n_grains)
        pace = rec.wall_time / t if t > 0 else float("nan")
        todo = 0.0 if t_arrest is not None or not t_max else max(0.0, t_max - t) * pace / 3600
        left += todo
        arrested = f"t = {t_arrest:g}" if t_arrest is not None else "no"
        print(f"{rel:44s} {t:7.1f} {arrested:>9s} {pace:9.1f}" + (f" {todo:11.3g}" if t_max else ""))
    if t_max:
        print(f"left to t = {t_max:g}: {left:.3g} core-hours at each run's own pace so far")


def main(argv: list[str]) -> None:
    if len(argv) in (2, 3) and argv[0] == "status":
        status(argv[1], float(argv[2]) if len(argv) == 3 else None)
        return
    if len(argv) != 3 or argv[0] not in ("save", "restore"):
        sys.exit(__doc__)
    _, src, dst = argv      # save and restore are the same copy, named for its direction
    if not checkpoints(src):
        sys.exit(f"no checkpoints under {os.path.join(src, CHECKPOINTS)}")
    carry(src, dst)


if __name__ == "__main__":
    main(sys.argv[1:])
