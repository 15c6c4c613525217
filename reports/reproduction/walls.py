"""Each seed's pair of plates, measured: where a grain can sit on them, and how that sets the
seed's shift of phi_c (fits.csv's d_seed) if the walls only changed the volume left to grains.

    python reports/reproduction/walls.py CONFIG FITS_CSV OUT.csv [MORE_SEEDS]

A grain (diameter 1) touching a bead (diameter 1) of the bottom plate at horizontal distance
r < 1 has its centre at z_bead + sqrt(1 - r^2), and none is lower than the backstop allows
(z = h); the top plate likewise, mirrored. The surface a grain's centre can reach is the
highest of these over the plate (the lowest, for the top; geometry.reachable_surface). The gap
between the two surfaces, averaged over the plate, is the room the walls leave: a seed whose
gap is wider by a fraction e packs its grains at a phi lower by phi e, so its phi_c in the
box's nominal phi is higher by about phi_c e (`d_from_gap`, with the seeds' mean taken off,
as the fit's d_seed sum to zero). The room's height is taken as the centres' gap; taken as
the bodies' (gap + 1), e and the slope printed change by 15 %. Roughness: the sd of each surface.
Seeds not yet fitted (MORE_SEEDS) get `d_predicted`, the fitted seeds' slope times their
d_from_gap, with d_predicted_err: their walls' shift, predicted before any run of them
(predict.py's WALLS_CSV).
"""
import sys

import numpy as np
import pandas as pd
import yaml
from scipy.stats import pearsonr

from engine.geometry import make_plates, reachable_surface
from engine.params import Params
from engine.readings import READINGS

def measure(p: Params) -> dict:
    """The room and roughness of seed p.seed's pair of plates."""
    plates = make_plates(p, np.random.default_rng(p.seed))     # as start.initial_state: the seed's first draws
    bottom = reachable_surface(plates.bottom, p.lx, p.ly, p.plate_height, from_above=True)
    top = reachable_surface(plates.top_base, p.lx, p.ly, p.lz - p.plate_height, from_above=False)
    return dict(bottom_mean=bottom.mean(), top_mean=top.mean(), gap=(top - bottom).mean(),
                bottom_sd=bottom.std(), top_sd=top.std())


def main(config: str, fits_csv: str, out: str, more_seeds: list[int]) -> None:
    cfg = yaml.safe_load(open(config))["engine"]
    reading = READINGS[cfg["reading"]]
    fits = pd.read_csv(fits_csv)
    shifts = fits[fits.quantity.str.startswith("d_seed")].set_index("seed").value
    phi_c = fits[fits.quantity.str.startswith("phi_c(F), seeds")].value.mean()
    fitted = sorted(int(s) for s in shifts.index)
    table = pd.DataFrame([dict(seed=seed, d_seed=shifts.get(float(seed), np.nan),
                               **measure(Params(lx=cfg["lx"], ly=cfg["ly"], lz=cfg["lz"], seed=seed, **reading)))
                          for seed in fitted + sorted(set(more_seeds) - set(fitted))])
    seen = table.seed.isin(fitted)
    e = table.gap / table.gap[seen].mean() - 1
    table["d_from_gap"] = phi_c * (e - e[seen].mean())
    x, y = table.d_from_gap[seen].to_numpy(), table.d_seed[seen].to_numpy()
    r = pearsonr(x, y)
    # both sum to zero over the fitted seeds: a line through the origin, its scatter over n - 1
    slope = x @ y / (x @ x)
    scatter = np.sqrt(np.sum((y - slope * x) ** 2) / (len(x) - 1))
    # a seed not yet run: its shift as the fitted seeds' walls say, before any run of it, with
    # the error of a new point about the line (its scatter and the slope's error)
    table["d_predicted"] = slope * table.d_from_gap
    table["d_predicted_err"] = scatter * np.sqrt(1 + table.d_from_gap ** 2 / (x @ x))
    table.round(5).to_csv(out, index=False)
    print(table.round(5).to_string(index=False))
    print(f"d_seed against d_from_gap: correlation {r.statistic:.2f} (p = {r.pvalue:.4f} over {len(fitted)} seeds), "
          f"slope {slope:.2f} (1 if the room were all), scatter about it {scatter:.5f}")


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    main(*sys.argv[1:4], [int(s) for s in sys.argv[4:]])
