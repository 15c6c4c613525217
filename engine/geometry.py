"""Box, rough plates and the grains' starting positions (before relaxation).

Plates (docs/model.md): round(a_p lx ly / (pi/4)) glued beads of diameter 1 each,
x and y uniform over the plate, bottom beads at z = h + eps, top beads at
z = lz - h + eps, eps uniform in [-jitter, jitter].
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .params import Params


@dataclass
class Plates:
    """Bead positions of both plates. The top beads' x is `top_base[:, 0] + X` (mod lx)."""
    bottom: np.ndarray      # (n_bottom, 3)
    top_base: np.ndarray    # (n_top, 3), plate at X = 0

    @property
    def n_bottom(self) -> int:
        return len(self.bottom)

    @property
    def n_top(self) -> int:
        return len(self.top_base)

    def bead_positions(self, x_plate: float, lx: float) -> np.ndarray:
        """All beads, bottom first then top, with the top plate displaced by x_plate."""
        top = self.top_base.copy()
        top[:, 0] = np.mod(top[:, 0] + x_plate, lx)
        return np.concatenate([self.bottom, top]).reshape(-1, 3)


def make_plates(p: Params, rng: np.random.Generator) -> Plates:
    n = p.n_beads_per_plate
    def plate(z0):
        xyz = np.empty((n, 3))
        xyz[:, 0] = rng.uniform(0.0, p.lx, n)
        xyz[:, 1] = rng.uniform(0.0, p.ly, n)
        xyz[:, 2] = z0 + rng.uniform(-p.plate_jitter, p.plate_jitter, n)
        return xyz
    return Plates(bottom=plate(p.plate_height), top_base=plate(p.lz - p.plate_height))


def reachable_surface(beads: np.ndarray, lx: float, ly: float, backstop: float, from_above: bool,
                      step: float = 0.05) -> np.ndarray:
    """Height a grain's centre (diameter 1) can reach on a plate of beads (diameter 1), on a
    grid of `step` (x along the first axis): from above on the bottom plate, the highest of
    z_bead + sqrt(1 - r^2) over the beads within r < 1 across the periodic plate, and never
    below the backstop's reach `backstop` (h); from below on the top plate, mirrored."""
    sign = 1.0 if from_above else -1.0
    nx, ny = int(round(lx / step)), int(round(ly / step))
    reach = int(math.ceil(1.0 / step))
    off = np.arange(-reach, reach + 1)
    ix = np.rint(beads[:, 0] / step).astype(int)[:, None, None] + off[None, :, None]
    iy = np.rint(beads[:, 1] / step).astype(int)[:, None, None] + off[None, None, :]
    dx = ix * step - beads[:, 0, None, None]
    dy = iy * step - beads[:, 1, None, None]
    r2 = dx * dx + dy * dy
    near = r2 < 1.0
    height = sign * beads[:, 2, None, None] + np.sqrt(np.where(near, 1.0 - r2, 0.0))
    surface = np.full(nx * ny, sign * backstop)
    cells = (ix % nx) * ny + iy % ny
    np.maximum.at(surface, cells[near], height[near])
    return sign * surface.reshape(nx, ny)


def no_plates() -> Plates:
    return Plates(bottom=np.empty((0, 3)), top_base=np.empty((0, 3)))


def grain_z_range(p: Params) -> tuple[float, float]:
    """Where grain centres are placed at the start: between the highest bead centres of
    the two plates, so that no grain starts caged between a plate and its backstop."""
    return p.plate_height + p.plate_jitter, p.lz - p.plate_height - p.plate_jitter


def random_positions(p: Params, rng: np.random.Generator) -> np.ndarray:
    """Disordered start before relaxation: uniform in the box between the plates."""
    n = p.n_grains
    z_lo, z_hi = grain_z_range(p)
    pos = np.empty((n, 3))
    pos[:, 0] = rng.uniform(0.0, p.lx, n)
    pos[:, 1] = rng.uniform(0.0, p.ly, n)
    pos[:, 2] = rng.uniform(z_lo, z_hi, n)
    return pos


def layered_positions(p: Params, rng: np.random.Generator) -> np.ndarray:
    """Ordered start: close-packed (triangular) planes parallel to the plates, ABC stacked.

    Each plane has nx grains per row and ny rows (ny even, so the lattice is periodic),
    spacings lx/nx >= 1 and ly/ny >= sqrt(3)/2. The planes span the gap from plate to
    plate (the outer ones rest in the beads' roughness, so that both plates grip the
    crystal): the fewest planes that hold N grains, evenly spaced (at least as many as fit
    where neighbouring planes touch would leave up to a plane's worth of vacancies: 17 % at
    phi = 0.614 in the study's box, whose relaxed start then had psi6 = 0.63, no crystal).
    The sites left over are left empty at random (vacancies), so that N is the same as for
    the disordered start.
    """
    n = p.n_grains
    nx = max(1, int(math.floor(p.lx)))
    ny = max(2, 2 * int(math.floor(p.ly / math.sqrt(3.0))))
    ax, ay = p.lx / nx, p.ly / ny
    per_plane = nx * ny
    z_lo = p.plate_height + p.plate_jitter + 0.5
    z_hi = p.lz - p.plate_height - p.plate_jitter - 0.5
    n_planes = int(math.ceil(n / per_plane))
    zs = np.linspace(z_lo, z_hi, n_planes) if n_planes > 1 else np.array([0.5 * (z_lo + z_hi)])
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    ix, iy = ix.ravel(), iy.ravel()
    sites = []
    for layer, z in enumerate(zs):
        shift = layer % 3        # A, B, C: offset by the triangle's centroid (ax/2, ay/3)
        x = (ix + 0.5 * (iy % 2) + 0.5 * shift) * ax
        y = (iy + shift / 3.0) * ay
        sites.append(np.column_stack([np.mod(x, p.lx), np.mod(y, p.ly), np.full(per_plane, z)]))
    sites = np.concatenate(sites)
    keep = np.sort(rng.choice(len(sites), size=n, replace=False))
    return sites[keep].copy()
