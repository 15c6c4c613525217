"""The study's figures, drawn from the merged tables (and, for the sections, one run file).

Each function takes data already loaded and a path stem; it writes stem.png and stem.pdf
(only the PNG, and smaller, within small_pngs_only: for reports that commit their figures).
"""
from __future__ import annotations

import contextlib


import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

from ..params import BEAD_RADIUS, GRAIN_RADIUS  # noqa: E402
from .regimes import DISORDERED, JAMMED, ORDERED  # noqa: E402

plt.rcParams.update({"font.size": 10, "axes.labelsize": 11, "legend.fontsize": 8, "figure.dpi": 120,
                     "savefig.bbox": "tight"})
REGIME_STYLE = {DISORDERED: dict(marker="o", color="tab:blue", label="disordered flow"),
                ORDERED: dict(marker="*", color="tab:orange", label="ordered flow", markersize=10),
                JAMMED: dict(marker="x", color="tab:red", label="jammed"),
                "failed": dict(marker=".", color="0.6", label="could not be prepared")}
ETA_LABEL = r"$\eta = F/\langle v_{shear}\rangle$  [$m\,d^{-1}t^{-1}$]"
SINGLE_RUN_SHIFT = 1.002       # single runs drawn this factor right of their cell in 1/phi
# forces are drawn as the study's: the force on its 16 x 16 plate at the run's shear stress
F_LABEL = r"$F$ on the study's 16$\times$16 plate ($=256\,\sigma$)  [$m\,d\,t^{-2}$]"


PNG_DPI = 150
SAVE_PDF = True


@contextlib.contextmanager
def small_pngs_only(dpi: int = 80):
    """Within it, figures are written as small PNGs and no PDFs: for reports that commit their
    figures to git. The module's settings come back after it."""
    global PNG_DPI, SAVE_PDF
    saved = PNG_DPI, SAVE_PDF
    PNG_DPI, SAVE_PDF = dpi, False
    try:
        yield
    finally:
        PNG_DPI, SAVE_PDF = saved


def _save(fig, stem: str) -> None:
    fig.savefig(f"{stem}.png", dpi=PNG_DPI)
    if SAVE_PDF:
        fig.savefig(f"{stem}.pdf")
    plt.close(fig)


def _note(ax, text):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=9, color="0.3", wrap=True)


def _nearest(values, target):
    values = np.asarray(values, float)
    return float(values[np.argmin(np.abs(values - target))])


def _forces_nearest(runs: xr.Dataset, study_force: float) -> tuple[float, float]:
    """(the study's F of the runs nearest to study_force, the same force on this box's plate)."""
    f = _nearest(runs.study_force.values, study_force)
    return f, float(runs.force.values[np.argmin(np.abs(runs.study_force.values - f))])


def fig_vshear(runs: xr.Dataset, study_force: float, phis: list[float], stem: str, start: str = "disordered") -> None:
    """Fig. 1: v_shear(t) at one F for three phi, every seed; each run's stationary part
    marked by its mean (dashed, from the start of the stationary part on)."""
    f, box_f = _forces_nearest(runs, study_force)
    fig, axes = plt.subplots(len(phis), 1, figsize=(6, 2.2 * len(phis)), sharex=True, squeeze=False)
    names = {-1: "failed", 0: DISORDERED, 1: ORDERED, 2: JAMMED}
    for ax, phi in zip(axes[:, 0], phis):
        ph = _nearest(runs.phi.values, phi)
        sel = runs.sel(start=start, force=box_f, phi=ph)
        for seed in sel.seed.values:
            run = sel.sel(seed=seed)
            v = run.v_shear
            if np.all(np.isnan(v)):
                continue
            line, = ax.plot(sel.time, v, lw=0.8, label=f"seed {int(seed)}")
            t0, mean = float(run.window_start), float(run.v_shear_mean)
            if np.isfinite(t0) and np.isfinite(mean):
                t_end = float(run.t_end)
                ax.plot([t0, t_end], [mean, mean], ls="--", lw=1.2, color=line.get_color(),
                        alpha=1.0 if bool(run.stationary) else 0.4)
        codes = sel.regime_code.values
        codes = codes[np.isfinite(codes)]       # (a seed that has no run at this cell)
        tally = ", ".join(sorted({names[int(c)] for c in codes}))
        flowing = int(np.isin(codes, [0, 1]).sum())
        if flowing:
            tally += f"; {int(sel.stationary.sum())} of {flowing} flowing runs stationary"
        ax.set_title(rf"$\phi$ = {ph:.3f}, F = {f:g}: {tally}", fontsize=9)
        ax.set_ylabel(r"$v_{shear}$ [$d/t$]")
        ax.axhline(0, color="0.7", lw=0.5)
    axes[-1, 0].set_xlabel(r"$t$  [time unit of docs/model.md]")
    axes[0, 0].legend(loc="best", ncol=3)
    fig.text(0.01, -0.01, "dashed: mean over the stationary part (faint: too short to trust)", fontsize=7,
             color="0.3")
    _save(fig, stem)


def fig_order(runs: xr.Dataset, study_force: float, phis: list[float], stem: str, start: str = "disordered") -> None:
    """Fig. 1's companion, the study's signature of ordering beside v_shear: for the runs of
    Fig. 1, the in-layer order psi6, the layering (S at k_z = 2 pi/d and the peak of the k_z
    scan) and the layer spacing 2 pi / k_z of that peak, against t."""
    f, box_f = _forces_nearest(runs, study_force)
    fig, axes = plt.subplots(len(phis), 3, figsize=(11, 2.2 * len(phis)), sharex=True, squeeze=False,
                             layout="constrained")
    for row, phi in zip(axes, phis):
        ph = _nearest(runs.phi.values, phi)
        sel = runs.sel(start=start, force=box_f, phi=ph)
        for k, seed in enumerate(sel.seed.values):
            run = sel.sel(seed=seed)
            if np.all(np.isnan(run.v_shear)):
                continue
            colour = f"C{k}"
            row[0].plot(sel.time, run.psi6, lw=0.8, color=colour, label=f"seed {int(seed)}")
            row[1].plot(sel.time, run.S_peak, lw=0.8, color=colour)
            row[1].plot(sel.time, run.S_k, lw=0.8, ls=":", color=colour)
            row[2].plot(sel.time, 2 * np.pi / run.kz_peak, lw=0.8, color=colour)
        row[0].set_ylabel(r"$\psi_6$")
        row[1].set(ylabel=r"$S(k_z)$", yscale="log")
        row[2].set_ylabel(r"layer spacing [$d$]")
        row[0].set_title(rf"$\phi$ = {ph:.3f}, F = {f:g}: in-layer order", fontsize=9)
        row[1].set_title("layering: scan peak (solid), at $k_z = 2\\pi/d$ (dotted)", fontsize=9)
        row[2].set_title(r"$2\pi/k_z$ of the scan peak", fontsize=9)
    for ax in axes[-1]:
        ax.set_xlabel(r"$t$")
    axes[0, 0].legend(loc="best")
    _save(fig, stem)


def fig_profiles(runs: list[xr.Dataset], order_psi6: float, stem: str) -> None:
    """Density and velocity profiles across the gap, early and late in each run (and, where
    the run ordered, psi6 > order_psi6, just before): one row per run."""
    fig, axes = plt.subplots(len(runs), 2, figsize=(8, 2.4 * max(1, len(runs))), squeeze=False,
                             layout="constrained")
    for row, run in zip(axes, runs):
        pt = run.profile_time.values
        study_f = run.attrs.get("study_force", run.attrs["force"])
        row[0].set_title(rf"$\phi$ = {run.attrs['phi']:g}, F = {study_f:g}, seed {run.attrs['seed']}, "
                         f"{run.attrs['start']}: density", fontsize=9)
        row[1].set_title(r"$v_x(z)$", fontsize=9)
        if len(pt) == 0:
            _note(row[0], "no profile recorded")
            continue
        picks = {pt[0], pt[-1]}
        psi = run.psi6.values
        jump = np.flatnonzero(psi > order_psi6)
        if jump.size and run.time.values[jump[0]] > pt[0]:
            picks.add(pt[max(0, np.searchsorted(pt, run.time.values[jump[0]]) - 1)])
        for t in sorted(picks):
            prof = run.sel(profile_time=t)
            row[0].plot(run.z, prof.profile_density, lw=0.9, label=f"window ending t = {t:g}")
            row[1].plot(run.z, prof.profile_vx, lw=0.9)
        row[0].set(xlabel=r"$z$ [$d$]", ylabel="local packing fraction")
        row[1].set(xlabel=r"$z$ [$d$]", ylabel=r"$v_x$ [$d/t$]")
        row[0].legend(loc="upper center", fontsize=7)
    _save(fig, stem)


def _split_settled(g: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    settled = g.stationary.astype(bool)
    return g[settled], g[~settled]


def _split_fitted(flows: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(flows the fits may take, flows of a cell where some seeds arrest, which they leave out)."""
    partial = flows.n_jammed > 0
    return flows[~partial], flows[partial]


def _partial_points(ax, x, y, yerr, color, label=None):
    ax.errorbar(x, y, yerr=yerr, fmt="D", mfc="none", mec=color, ecolor=color, ms=5, capsize=2, ls="none",
                label=label)


def _transient_points(ax, x, y, yerr=None, label=None):
    ax.errorbar(x, y, yerr=yerr, fmt="o", mfc="none", mec="0.55", ecolor="0.75", ms=4, capsize=2, ls="none",
                label=label)


def _circles(ax, x, y, radius, color):
    ax.add_collection(EllipseCollection(2 * radius, 2 * radius, np.zeros_like(x), units="xy",
                                        offsets=np.column_stack([x, y]), offset_transform=ax.transData,
                                        facecolors=color, edgecolors="k", linewidths=0.3))


def plane_cut(position, axis: int, level: float, radius: float, period: float | None = None):
    """The spheres of `radius` at `position` that the plane x_axis = level cuts: (which, the radii
    of their circles of cut, sqrt(R^2 - distance^2)). `period`: the box length along axis, if
    periodic there."""
    dist = np.asarray(position)[:, axis] - level
    if period:
        dist -= period * np.round(dist / period)
    which = np.abs(dist) < radius
    return which, np.sqrt(radius ** 2 - dist[which] ** 2)


def section_frames(run: xr.Dataset) -> list[tuple[float, np.ndarray, float]]:
    """The configurations a run can be cut at, as (t, grain positions, x_plate): each snapshot,
    and the run's end state where it lies past the last snapshot (so that a run that ordered
    between snapshots, or after its last, is shown ordered)."""
    frames = [(float(t), run.snapshot_position.isel(snapshot_time=k).values,
               float(np.interp(t, run.time.values, run.x_plate.values)))
              for k, t in enumerate(run.snapshot_time.values)]
    t_end = run.attrs.get("t_end")
    if "grain_position_final" in run and t_end is not None and (not frames or t_end > frames[-1][0] + 1e-9):
        frames.append((float(t_end), run.grain_position_final.values, float(run.attrs["x_plate_final"])))
    return frames


def section_cuts(run: xr.Dataset, position: np.ndarray, x_plate: float) -> dict:
    """Grain positions `position` (a frame of section_frames) cut by the ZX plane y = ly/2 and
    by the YX plane through the densest layer near mid-height: {panel: [(kind, x, y, radii),
    ...]} for kind 'grain' and 'bead', with the top plate's beads moved by x_plate."""
    lx, ly, lz = run.attrs["lx"], run.attrs["ly"], run.attrs["lz"]
    pos = np.asarray(position)
    top = run.top_bead_position_initial.values.copy()
    top[:, 0] = (top[:, 0] + x_plate) % lx
    beads = np.concatenate([run.bottom_bead_position.values, top])
    near = pos[np.abs(pos[:, 2] - lz / 2) < 0.5, 2]
    counts, edges = np.histogram(near, bins=10, range=(lz / 2 - 0.5, lz / 2 + 0.5))
    z_layer = 0.5 * (edges[np.argmax(counts)] + edges[np.argmax(counts) + 1])
    r_grain, r_bead = GRAIN_RADIUS, run.attrs.get("bead_radius", BEAD_RADIUS)
    cuts = {"zx": [], "yx": [], "z_layer": z_layer}
    for kind, p, r in (("grain", pos, r_grain), ("bead", beads, r_bead)):
        which, radii = plane_cut(p, 1, ly / 2, r, ly)
        cuts["zx"].append((kind, p[which, 0] % lx, p[which, 2], radii))
        which, radii = plane_cut(p, 2, z_layer, r)
        cuts["yx"].append((kind, p[which, 0] % lx, p[which, 1] % ly, radii))
    return cuts


SECTION_COLOURS = {"grain": "tab:blue", "bead": "0.15"}


def fig_sections(run: xr.Dataset, stem: str) -> None:
    """Fig. 2, as the study draws it: ZX (y = ly/2) and YX sections at each snapshot time and at
    the run's end (section_frames), each sphere drawn as its cut by the plane (circles of
    various sizes), the plates' beads dark. The YX plane goes through the densest layer near
    mid-height, so that it shows one layer."""
    frames = section_frames(run)
    lx, ly = run.attrs["lx"], run.attrs["ly"]
    fig, axes = plt.subplots(2, max(1, len(frames)), figsize=(4.2 * max(1, len(frames)), 7.0), squeeze=False,
                             layout="constrained")
    if not frames:
        _note(axes[0, 0], "this run saved no snapshot and no end state")
    for k, (t, position, x_plate) in enumerate(frames):
        cuts = section_cuts(run, position, x_plate)
        for panel, ax in (("zx", axes[0, k]), ("yx", axes[1, k])):
            for kind, x, y, radii in cuts[panel]:
                _circles(ax, x, y, radii, SECTION_COLOURS[kind])
        when = f"t = {t:g}" + (" (end)" if k >= run.sizes.get("snapshot_time", 0) else "")      # past the snapshots
        axes[0, k].set(xlim=(0, lx), ylim=(run.attrs["wall_lo"] - 0.5, run.attrs["wall_hi"] + 0.5), aspect="equal",
                       xlabel=r"$x$ [$d$]", ylabel=r"$z$ [$d$]", title=f"ZX section at y = {ly / 2:g}, {when}")
        axes[1, k].set(xlim=(0, lx), ylim=(0, ly), aspect="equal", xlabel=r"$x$ [$d$]", ylabel=r"$y$ [$d$]",
                       title=f"YX section at z = {cuts['z_layer']:.2f}, {when}")
    study_f = run.attrs.get("study_force", run.attrs["force"] / (lx * ly) * 256.0)
    fig.suptitle(rf"$\phi$ = {run.attrs['phi']:g}, F = {study_f:g} on the study's 16$\times$16 plate "
                 f"(F = {run.attrs['force']:g} on this {lx:g} x {ly:g} plate), seed {run.attrs['seed']}, "
                 f"{run.attrs['start']} start; plate beads dark", fontsize=10)
    _save(fig, stem)


def _power_line(ax, x, c, alpha, **kw):
    x = np.array([min(x), max(x)], float)
    ax.plot(x, np.exp(c) * x ** alpha, **kw)


def fig_eta_force(cells: pd.DataFrame, fits: dict, stem: str) -> None:
    """Fig. 3: eta(F) for several phi in disordered flow with the fitted power laws (with one
    amplitude per seed's walls where `fits` has them: fits.fit_bagnold_seeded; the line is at
    the seeds' mean amplitude); ordered flow beside it. `cells`: the flows table
    (merge.flow_table), the fits' own. Transient flows open and grey."""
    fig, (ax, ins) = plt.subplots(1, 2, figsize=(9, 4.2), gridspec_kw={"width_ratios": [2.2, 1]},
                                  layout="constrained")
    dis = cells[(cells.start == "disordered") & (cells.regime == DISORDERED)]
    alpha = {round(b["phi"], 6): b for b in fits.get("bagnold_seeded", fits["bagnold"])}
    colors = plt.cm.viridis(np.linspace(0, 0.9, max(1, dis.phi.nunique())))
    shown_transient = shown_partial = False
    for color, (phi, g) in zip(colors, dis.groupby("phi")):
        g = g.sort_values("study_force")
        b = alpha.get(round(phi, 6), {})
        lab = rf"$\phi$ = {phi:.3f}"
        if b.get("status") == "ok":
            lab += rf", $\alpha$ = {b['alpha']:.3f} ± {b['alpha_err']:.1g}"
        settled, transient = _split_settled(g)
        settled, partial = _split_fitted(settled)
        ax.errorbar(settled.study_force, settled.eta_mean, yerr=settled.eta_sem.fillna(0), fmt="o", color=color,
                    label=lab, ms=4, capsize=2)
        if len(partial):
            _partial_points(ax, partial.study_force, partial.eta_mean, partial.eta_sem.fillna(0), color,
                            label=None if shown_partial else "some seeds arrest (not fitted)")
            shown_partial = True
        if len(transient):
            _transient_points(ax, transient.study_force, transient.eta_mean,
                              label=None if shown_transient else "transient")
            shown_transient = True
        if b.get("status") == "ok":
            sel = settled[settled.study_force <= fits["bagnold_max_study_force"]]
            _power_line(ax, sel.study_force, b["log_C"], b["alpha"], color=color, lw=0.8)
    ax.set(xscale="log", yscale="log", xlabel=F_LABEL, ylabel=ETA_LABEL, title="Disordered flow")
    if len(dis) == 0:
        _note(ax, "no cell flowed disordered")
    ax.legend(loc="best", fontsize=7)
    order = cells[cells.regime == ORDERED]
    if len(order):
        for phi, g in order.groupby("phi"):
            g = g.sort_values("study_force")
            settled, transient = _split_settled(g)
            settled, partial = _split_fitted(settled)
            ins.errorbar(settled.study_force, settled.eta_mean, yerr=settled.eta_sem.fillna(0), fmt="*-", ms=7,
                         capsize=2, label=rf"$\phi$ = {phi:.3f}")
            if len(transient):
                _transient_points(ins, transient.study_force, transient.eta_mean)
            if len(partial):
                _partial_points(ins, partial.study_force, partial.eta_mean, partial.eta_sem.fillna(0), "0.4")
        o = fits["ordered"]
        title = "Ordered flow" + (rf": $\alpha$ = {o['alpha']:.3f} ± {o['alpha_err']:.1g}" if o.get("status") == "ok" else "")
        ins.set(xscale="log", yscale="log", xlabel=r"$F$ (study's plate)", title=title)
        ins.legend(loc="best", fontsize=7)
    else:
        _note(ins, "no run\nordered")
        ins.set(xticks=[], yticks=[], title="Ordered flow")
    _save(fig, stem)


def _collapse_panel(ax, flows: pd.DataFrame, divergence: dict, title: str) -> None:
    """eta / A(F) against each flow's distance to its phi_c: phi_c(F) - phi, or, where the fit
    has seed shifts (flows then carry a `seed` column), phi_c(F) + d_seed - phi."""
    if divergence.get("status") != "ok":
        _note(ax, "no divergence fit:\n" + divergence.get("status", ""))
        ax.set_title(title)
        return
    b = divergence["b"]
    dis = flows[(flows.start == "disordered") & (flows.regime == DISORDERED) & flows.stationary.astype(bool)]
    shift = {d["seed"]: d["shift"] for d in divergence.get("shifts", [])}
    gaps = []
    shown_partial = False
    for c in divergence["phi_c"]:
        g = dis[np.isclose(dis.study_force, c["study_force"])]
        gap = c["phi_c"] + (g.seed.map(shift).fillna(0.0) if shift else 0.0) - g.phi
        fitted, partial = _split_fitted(g)
        gaps.extend(gap[fitted.index])
        line = ax.errorbar(gap[fitted.index], fitted.eta_mean / c["A"], yerr=fitted.eta_sem.fillna(0) / c["A"],
                           fmt="o", ms=4, capsize=2, label=f"F = {c['study_force']:g}")
        if len(partial):
            _partial_points(ax, gap[partial.index], partial.eta_mean / c["A"], partial.eta_sem.fillna(0) / c["A"],
                            line[0].get_color(), label=None if shown_partial else "some seeds arrest (not fitted)")
            shown_partial = True
    gaps = np.array([x for x in gaps if x > 0])
    if len(gaps):
        x = np.geomspace(gaps.min(), gaps.max(), 20)
        ax.plot(x, x ** -b, "k--", lw=1, label=rf"$(\phi_c-\phi)^{{-b}}$, b = {b:.2f} ± {divergence['b_err']:.2f}")
    xlabel = r"$\phi_c(F) + d_{seed} - \phi$" if shift else r"$\phi_c(F) - \phi$"
    ax.set(xscale="log", yscale="log", xlabel=xlabel, ylabel=r"$\eta / A(F)$", title=title)
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.legend(loc="lower left", fontsize=8)
    ins = ax.inset_axes([0.62, 0.6, 0.34, 0.34])
    pc = pd.DataFrame(divergence["phi_c"])
    ins.errorbar(pc.study_force, pc.phi_c, yerr=pc.phi_c_err, fmt="s-", ms=3, capsize=2)
    ins.set_xscale("log")
    ins.xaxis.set_minor_formatter(NullFormatter())      # minor labels of a short log axis collide
    ins.set_xlabel("F (study's plate)", fontsize=7)
    ins.set_ylabel(r"$\phi_c$", fontsize=7)
    ins.tick_params(labelsize=6)


def fig_collapse(cells: pd.DataFrame, divergence: dict, stem: str, runs: pd.DataFrame | None = None,
                 shifted: dict | None = None) -> None:
    """Fig. 4: eta / A(F) against phi_c(F) - phi for every F (the stationary disordered flows
    of the flows table, the fit's); inset phi_c(F). Given each seed's flows (fits.seed_flows)
    and the fit with seed shifts, a second panel draws every run at its own seed's phi_c."""
    both = runs is not None and shifted is not None
    fig, axes = plt.subplots(1, 2 if both else 1, figsize=(11, 4.5) if both else (6, 4.5), squeeze=False)
    _collapse_panel(axes[0, 0], cells, divergence, "Divergence of the viscosity (stationary cells)")
    if both:
        _collapse_panel(axes[0, 1], runs, shifted, "Each seed's walls as a shift of phi_c (runs)")
    _save(fig, stem)


def _single_runs(a1, a2, runs: pd.DataFrame, study_force: float) -> None:
    """Each run small and faint just right of its cell, in its own regime: a cell is drawn in
    its seeds' majority regime, and this shows where the seeds split (and the seeds' spread)."""
    sel = runs[np.isclose(runs.study_force, study_force) & np.isfinite(runs.eta)]
    for (start, regime), g in sel.groupby(["start", "regime"]):
        st = dict(REGIME_STYLE.get(regime, REGIME_STYLE["failed"]), label=None, alpha=0.45)
        st["markersize"] = 0.6 * st.get("markersize", 6)
        fill = "none" if start == "ordered" else st["color"]
        x = SINGLE_RUN_SHIFT / g.phi
        a1.plot(x, g.eta, ls="none", mfc=fill, **st)
        a2.plot(x, g.S_k_after, ls="none", mfc=fill, **st)
        a2.plot(x, g.S_peak_after, ls="none", mfc="none", **dict(st, alpha=0.3))
    a1.plot([], [], "o", color="0.5", alpha=0.45, ms=3.6, label="each run (seed), small and faint")


def fig_eta_sk_phi(cells: pd.DataFrame, study_force: float, stem: str, runs: pd.DataFrame | None = None) -> None:
    """Fig. 5 (left): eta and S_k against 1/phi at one F, by regime and start; transient
    cells open and grey; with `runs`, each run beside its cell."""
    f = _nearest(cells.study_force.unique(), study_force)
    sel = cells[np.isclose(cells.study_force, f)]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(5.5, 5.5), sharex=True)
    if runs is not None:
        _single_runs(a1, a2, runs, f)
    for (start, regime), g in sel.groupby(["start", "regime"]):
        st = dict(REGIME_STYLE.get(regime, REGIME_STYLE["failed"]))
        st["label"] = f"{st['label']} ({start} start)"
        fill = "none" if start == "ordered" else st["color"]
        settled, transient = _split_settled(g[np.isfinite(g.eta_mean)])
        a1.errorbar(1 / settled.phi, settled.eta_mean, yerr=settled.eta_sem.fillna(0), ls="none",
                    mfc=fill, capsize=2, **st)
        if len(transient):
            _transient_points(a1, 1 / transient.phi, transient.eta_mean, label=f"transient ({start} start)")
        a2.plot(1 / g.phi, g.S_k_after, ls="none", mfc=fill, **st)
        peak = dict(st, label=None, alpha=0.45)
        a2.plot(1 / g.phi, g.S_peak_after, ls="none", mfc="none", **peak)
    a1.set(yscale="log", ylabel=ETA_LABEL, title=f"F = {f:g} (study's plate)")
    a2.set(xlabel=r"$1/\phi$", yscale="log", ylabel=r"$\langle S \rangle$ (stationary part)")
    a2.text(0.02, 0.04, r"full: $S_k$ at $k = 2\pi/d$ (the study's); faint: peak of the $k_z$ scan (the layers' own spacing)",
            transform=a2.transAxes, fontsize=6.5, color="0.3")
    a1.legend(loc="best", fontsize=7)
    if not (cells.regime == ORDERED).any():
        a2.text(0.02, 0.9, "no run of this grid ordered", transform=a2.transAxes, fontsize=8, color="0.3")
    _save(fig, stem)


def _diagram_x(cells: pd.DataFrame) -> np.ndarray:
    """A cell's x in the flow diagram: 1/phi, ordered starts drawn just beside (x 1.003)."""
    return np.where(cells.start == "ordered", 1.003, 1.0) / cells.phi.to_numpy(float)


def fig_flow_diagram(cells: pd.DataFrame, divergence: dict, stem: str, shifted: dict | None = None) -> None:
    """Fig. 5 (right): regimes in the (1/phi, F) plane with the fitted 1/phi_c(F): the fit with
    seed shifts (`shifted`, the seeds' mean) where it could be made, else the cells' fit."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    seen = set()
    for (start, regime), g in cells.groupby(["start", "regime"]):
        st = dict(REGIME_STYLE.get(regime, REGIME_STYLE["failed"]))
        label = f"{st.pop('label')} ({start} start)"
        fill = "none" if start == "ordered" else st["color"]
        if start == "ordered" and regime == JAMMED:
            st["marker"] = "+"                          # an open 'x' would look like a full one
            st["markersize"] = 9
        ax.plot(_diagram_x(g), g.study_force, ls="none", mfc=fill, label=label if label not in seen else None, **st)
        seen.add(label)
    transient = cells[~cells.stationary.astype(bool) & cells.regime.isin([DISORDERED, ORDERED])]
    if len(transient):
        ax.plot(_diagram_x(transient), transient.study_force, ls="none", marker="o", ms=12, mfc="none", mec="0.6",
                label="transient (not settled)")
    counts = cells.reindex(columns=["n_disordered", "n_ordered", "n_jammed"]).fillna(0).to_numpy()
    split = cells[(counts > 0).sum(axis=1) > 1]
    if len(split):
        ax.plot(_diagram_x(split), split.study_force, ls="none", marker="s", ms=13, mfc="none", mec="0.3",
                label="seeds split between regimes (drawn: the majority's; a tie, the denser state's)")
    by_seeds = shifted is not None and shifted.get("status") == "ok"
    fit = shifted if by_seeds else divergence
    if fit.get("status") == "ok":
        pc = pd.DataFrame(fit["phi_c"]).sort_values("study_force")
        # a marker at each fitted force, so that one force alone still draws what the legend names
        ax.errorbar(1 / pc.phi_c, pc.study_force, xerr=pc.phi_c_err / pc.phi_c ** 2, fmt="k|--", lw=1, ms=12,
                    capsize=3, label=r"fitted $1/\phi_c(F)$" + (" (seeds' mean)" if by_seeds else ""))
    ax.set(yscale="log", xlabel=r"$1/\phi$", ylabel=F_LABEL, title="Flow diagram")
    if not (cells.regime == ORDERED).any():
        ax.text(0.02, 0.02, "no run of this grid ordered", transform=ax.transAxes, fontsize=8, color="0.3")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7)
    _save(fig, stem)


def fig_arrest_band(table: pd.DataFrame, band: dict, stem: str) -> None:
    """Each disordered start at its gap to its own walls' jamming point (fits.shift_predictions:
    phi_c(F) + d_seed - phi), at its force, in the regime it reached; shaded, the band between
    the largest gap at which one arrested and the smallest at which one flowed (fits.arrest_band)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    ran = table[table.regime.isin([DISORDERED, ORDERED, JAMMED])]
    spread = 1.0 + 0.03 * (ran.seed - ran.seed.mean())       # each seed's row a little apart
    for regime, g in ran.groupby("regime"):
        st = REGIME_STYLE[regime]
        ax.plot(1e3 * g.gap, g.study_force * spread[g.index], ls="none", **st)
    lo, hi = sorted([band["arrested_max_gap"], band["flowing_min_gap"]])
    if np.isfinite(lo) and np.isfinite(hi):
        ax.axvspan(1e3 * lo, 1e3 * hi, color="0.85", zorder=0,
                   label=f"arrest band: arrested up to {1e3 * band['arrested_max_gap']:.1f}, "
                         f"flowed from {1e3 * band['flowing_min_gap']:.1f}")
    ax.axvline(0.0, color="k", lw=0.8, ls="--", label=r"the walls' own $\phi_c(F)$")
    ax.set(xscale="symlog", yscale="log", xlabel=r"$10^3\,(\phi_c(F) + d_{seed} - \phi)$", ylabel=F_LABEL,
           title="Each run at its distance from its walls' jamming point")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7)
    _save(fig, stem)


def fig_ordering_survival(km: pd.DataFrame, censored: np.ndarray, curves: dict, t_watched: float, t_study: float,
                          stem: str, title: str, bands: dict | None = None) -> None:
    """The fraction of flowing disordered starts still disordered against t: the Kaplan-Meier
    steps (ordering.kaplan_meier) with their interval, a tick where a run's watch ended without
    its ordering (its end or its arrest), and model curves {label: (t, S(t))}, solid over the
    times watched and dashed past them, up to the study's run length; `bands` {label: (t, S_low,
    S_high)}: a curve's interval, shaded in its colour."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    t = np.concatenate([[0.0], km.t, [t_watched]])
    # each column's steps from 1 at t = 0, its last value held to the longest watch
    steps = lambda column: np.concatenate([[1.0], km[column], km[column].iloc[-1:] if len(km) else [1.0]])
    s = steps("still_disordered")
    ax.step(t, s, where="post", color="k", lw=1.5, label="Kaplan-Meier (the runs as watched)")
    ax.fill_between(t, steps("low"), steps("high"), step="post", color="0.85", label="its 95 % interval")
    at = np.searchsorted(t, censored, side="right") - 1
    ax.plot(censored, s[at], ls="none", marker="|", color="k", markersize=8, label="a watch ended disordered")
    for (label, (tc, sc)), color in zip(curves.items(), ["tab:blue", "tab:orange", "tab:green", "tab:purple"]):
        tc, sc = np.asarray(tc, float), np.asarray(sc, float)
        inside = tc <= t_watched
        ax.plot(tc[inside], sc[inside], color=color, label=label)
        ax.plot(tc[~inside], sc[~inside], color=color, ls="--")
        if bands and label in bands:
            tb, low, high = bands[label]
            ax.fill_between(tb, low, high, color=color, alpha=0.15, lw=0, label="its 95 % interval (shape and scale)")
    ax.axvline(t_study, color="0.4", lw=0.8, ls=":", label=f"the study's run length (t = {t_study:g})")
    ax.set(xlim=(0, t_study * 1.02), ylim=(0, 1.02), xlabel=r"$t$  [time unit of docs/model.md]", ylabel="fraction still disordered",
           title=title)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7)
    _save(fig, stem)
