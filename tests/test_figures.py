"""Fig. 2's sections: each sphere drawn as its cut by the plane, the plates' beads where they
are; Figs. 3 and 4: the flows the fits leave out drawn apart; Fig. 3: the fit with one
amplitude per seed; Fig. 5: each run of a cell whose seeds split between regimes; the arrest
band: each run at its gap to its own phi_c."""
import numpy as np
import pytest
import xarray as xr

from engine.analysis.figures import fig_sections, plane_cut, section_cuts, section_frames


def test_plane_cut_gives_each_sphere_its_circle_of_cut():
    pos = np.array([[0.0, 5.0, 0.0],     # in the plane: full radius
                    [0.0, 5.25, 0.0],    # R/2 away: sqrt(3)/2 R
                    [0.0, 5.6, 0.0],     # beyond R: not cut
                    [0.0, 9.9, 0.0]])    # 0.1 away through the periodic boundary (ly = 10, plane at 0)
    which, radii = plane_cut(pos, 1, 5.0, 0.5, 10.0)
    assert which.tolist() == [True, True, False, False]
    assert np.allclose(radii, [0.5, np.sqrt(3) / 4])
    which, radii = plane_cut(pos, 1, 0.0, 0.5, 10.0)
    assert which.tolist() == [False, False, False, True]
    assert np.allclose(radii, [np.sqrt(0.25 - 0.01)])
    which, _ = plane_cut(pos, 1, 0.0, 0.5)    # not periodic: 9.9 is far from 0
    assert not which.any()


def _run_with_one_snapshot(x_plate_at_snapshot):
    lx = ly = 6.0
    grains = np.array([[1.0, 3.0, 2.0], [2.0, 3.3, 2.1], [4.0, 1.0, 2.0]])
    top = np.array([[1.0, 3.0, 4.5]])
    bottom = np.array([[2.0, 3.3, -0.5]])
    time = np.array([0.0, 1.0, 2.0])
    return xr.Dataset(
        {"snapshot_position": (("snapshot_time", "grain", "xyz"), grains[None]),
         "x_plate": ("time", np.array([0.0, x_plate_at_snapshot / 2, x_plate_at_snapshot])),
         "top_bead_position_initial": (("top_bead", "xyz"), top),
         "bottom_bead_position": (("bottom_bead", "xyz"), bottom)},
        coords={"snapshot_time": [2.0], "time": time},
        attrs=dict(lx=lx, ly=ly, lz=4.0, wall_lo=-0.5, wall_hi=4.5, phi=0.6, force=1.0, seed=1, start="disordered"))


def test_sections_cut_grains_and_beads_with_the_top_plate_moved(tmp_path):
    run = _run_with_one_snapshot(x_plate_at_snapshot=5.5)
    (t, position, x_plate), = section_frames(run)      # a run file without its end state: the snapshot only
    assert t == 2.0 and x_plate == 5.5
    cuts = section_cuts(run, position, x_plate)
    zx = {kind: (x, z, r) for kind, x, z, r in cuts["zx"]}
    x, z, r = zx["grain"]            # the plane y = 3 cuts the first two grains
    assert np.allclose(x, [1.0, 2.0]) and np.allclose(r, [0.5, 0.4])
    x, z, r = zx["bead"]             # bottom bead as it is, top bead moved by 5.5 and wrapped (1 + 5.5 - 6)
    assert np.allclose(x, [2.0, 0.5]) and np.allclose(z, [-0.5, 4.5]) and np.allclose(r, [0.4, 0.5])
    yx = {kind: (x, y, r) for kind, x, y, r in cuts["yx"]}
    assert len(yx["grain"][0]) == 3 and len(yx["bead"][0]) == 0   # a plane near z = 2 misses the plates
    fig_sections(run, str(tmp_path / "fig2"))
    assert (tmp_path / "fig2.png").stat().st_size > 1000


def test_sections_add_the_end_state_of_a_run_that_went_on_past_its_last_snapshot(tmp_path):
    """A run that ordered after its last snapshot is shown at its end: the end state is a frame,
    cut with the top plate where it stood at t_end; an end at the last snapshot adds none."""
    run = _run_with_one_snapshot(x_plate_at_snapshot=5.5)
    final = np.array([[3.0, 3.0, 2.0], [2.0, 1.0, 2.0], [4.0, 3.2, 2.05]])
    run["grain_position_final"] = (("grain", "xyz"), final)
    run.attrs.update(t_end=7.5, x_plate_final=8.0)
    frames = section_frames(run)
    assert [f[0] for f in frames] == [2.0, 7.5] and frames[1][2] == 8.0
    assert np.array_equal(frames[1][1], final)
    zx = {kind: (x, z, r) for kind, x, z, r in section_cuts(run, frames[1][1], frames[1][2])["zx"]}
    assert np.allclose(zx["grain"][0], [3.0, 4.0]) and np.allclose(zx["grain"][2], [0.5, np.sqrt(0.21)])
    assert np.allclose(zx["bead"][0], [2.0, 3.0])       # the top bead moved by 8: (1 + 8) mod 6
    run.attrs["t_end"] = 2.0
    assert len(section_frames(run)) == 1
    run.attrs["t_end"] = 7.5
    fig_sections(run, str(tmp_path / "fig2"))
    assert (tmp_path / "fig2.png").stat().st_size > 1000


def test_figs_3_and_4_mark_a_cell_where_some_seeds_arrest_as_not_fitted(tmp_path, monkeypatch):
    """The cell the pooled fits leave out (phi = 0.62, F = 4e4: seed 1 arrests, seed 2 flows) is
    drawn apart, open and labelled, at its eta; the other cells as fitted points."""
    import engine.analysis.figures as figures
    from engine.analysis.fits import fit_all, seed_flows
    from engine.analysis.merge import flow_table
    from test_fits import partly_arrested_grid
    runs, _ = partly_arrested_grid(tmp_path)
    flows = flow_table(runs)
    fits = fit_all(flows, {"bagnold_max_study_force": 4e4, "phi_min": 0.5, "phi_max": 0.7}, runs)
    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, stem: drawn.append(fig))
    figures.fig_eta_force(flows, fits, str(tmp_path / "fig3"))
    figures.fig_collapse(flows, fits["divergence"], str(tmp_path / "fig4"), seed_flows(runs),
                         fits["divergence_shifted"])
    eta = float(flows[(flows.phi == 0.62)].eta_mean.iloc[0])
    for ax in (drawn[0].axes[0], drawn[1].axes[0]):
        labels = ax.get_legend_handles_labels()[1]
        assert labels.count("some seeds arrest (not fitted)") == 1
        marked = [ln for ln in ax.lines if ln.get_marker() == "D"]
        assert len(marked) == 1 and marked[0].get_mfc() == "none"
        y = marked[0].get_ydata()
        scale = 1.0 if ax is drawn[0].axes[0] else fits["divergence"]["phi_c"][1]["A"]
        assert len(y) == 1 and y[0] == pytest.approx(eta / scale)
        assert sum(len(ln.get_xdata()) for ln in ax.lines if ln.get_marker() == "o") == 8
    right = drawn[1].axes[1]        # each seed's runs at its own phi_c: seed 2's run is one of them
    assert not [ln for ln in right.lines if ln.get_marker() == "D"]
    assert sum(len(ln.get_xdata()) for ln in right.lines if ln.get_marker() == "o") == 17


def test_fig3_draws_the_seed_amplitude_fit_where_the_runs_are_given(tmp_path, monkeypatch):
    """Seeds whose walls scale eta by 0.8 and 1.25: Fig. 3's label gives alpha and its error from
    the fit with one amplitude per seed, and its line runs at the seeds' mean amplitude."""
    import engine.analysis.figures as figures
    from engine.analysis.fits import fit_all
    from engine.analysis.merge import flow_table
    from test_fits import _bagnold_runs
    forces = (1e3, 4e3, 1e4)
    runs = _bagnold_runs(tmp_path, {(seed, f): a for seed, a in {1: 0.8, 2: 1.25}.items() for f in forces}, forces)
    flows = flow_table(runs)
    fits = fit_all(flows, {"bagnold_max_study_force": 1e4, "phi_min": 0.5, "phi_max": 0.7}, runs)
    seeded, pooled = fits["bagnold_seeded"][0], fits["bagnold"][0]
    assert f"{seeded['alpha_err']:.1g}" != f"{pooled['alpha_err']:.1g}"
    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, stem: drawn.append(fig))
    figures.fig_eta_force(flows, fits, str(tmp_path / "fig3"))
    ax = drawn[0].axes[0]
    assert any(f"{seeded['alpha']:.3f} ± {seeded['alpha_err']:.1g}" in label
               for label in ax.get_legend_handles_labels()[1])
    line = [ln for ln in ax.lines if ln.get_linestyle() == "-" and ln.get_marker() in ("None", "", None)][0]
    x, y = line.get_xdata(), line.get_ydata()
    assert y[0] == pytest.approx(np.sqrt(0.8 * 1.25) * x[0] ** 0.4, rel=1e-3)


def test_fig5_draws_each_run_of_a_cell_whose_seeds_split_in_its_own_regime(monkeypatch):
    """0.624: two seeds order (eta ~ 1300), two stay disordered (eta ~ 12000); the cell is drawn
    ordered, and its runs beside it, two as ordered stars and two as disordered circles; the
    flow diagram rings it."""
    import pandas as pd
    import engine.analysis.figures as figures
    from engine.analysis.figures import SINGLE_RUN_SHIFT
    from engine.analysis.regimes import DISORDERED, ORDERED
    runs = pd.DataFrame(dict(start="disordered", study_force=1e5, phi=[0.619, 0.619, 0.624, 0.624, 0.624, 0.624],
                             regime=[DISORDERED, DISORDERED, DISORDERED, ORDERED, ORDERED, DISORDERED],
                             eta=[6000.0, 5500.0, 11000.0, 1400.0, 1200.0, 14000.0], eta_sem=50.0,
                             S_k_after=[40.0, 41, 40, 48, 49, 36], S_peak_after=[150.0, 152, 157, 1178, 1236, 146],
                             stationary=True))
    cells = pd.DataFrame(dict(start="disordered", study_force=1e5, phi=[0.619, 0.624], regime=[DISORDERED, ORDERED],
                              eta_mean=[5750.0, 1300.0], eta_sem=[250.0, 100.0], S_k_after=[40.5, 43.0],
                              S_peak_after=[151.0, 680.0], stationary=True))
    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, stem: drawn.append(fig))
    figures.fig_eta_sk_phi(cells, 1e5, "unused", runs)
    top = drawn[0].axes[0]
    x_run = SINGLE_RUN_SHIFT / 0.624
    at = {}
    for ln in top.lines:
        x, y = np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)
        for xi, yi in zip(x, y):
            if xi == pytest.approx(x_run):
                at.setdefault(ln.get_marker(), []).append(yi)
    assert sorted(at["*"]) == [1200.0, 1400.0] and sorted(at["o"]) == [11000.0, 14000.0]
    assert "each run (seed), small and faint" in top.get_legend_handles_labels()[1]
    # the flow diagram rings the cell whose seeds split, and only it
    cells = cells.assign(n_disordered=[2, 2], n_ordered=[0, 2], n_jammed=0, study_force=1e5)
    figures.fig_flow_diagram(cells, {"status": "no fit"}, "unused")
    ringed = [ln for ln in drawn[1].axes[0].lines if ln.get_marker() == "s"]
    assert len(ringed) == 1 and np.allclose(ringed[0].get_xdata(), [1 / 0.624])


def test_the_arrest_band_figure_shades_where_seen_runs_stopped_short(monkeypatch):
    """Runs arrest up to 2.4e-3 below their walls' own phi_c and flow from 3.6e-3: the band is
    shaded between, in the figure's units of 1e-3, with each run at its gap."""
    import pandas as pd
    import engine.analysis.figures as figures
    from engine.analysis.fits import arrest_band
    seen = pd.DataFrame({"gap": [-0.004, 0.0024, 0.0036, 0.0095], "study_force": 1e5, "seed": [1, 2, 3, 4],
                         "regime": ["jammed", "jammed", "disordered", "ordered"]})
    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, stem: drawn.append(fig))
    figures.fig_arrest_band(seen, arrest_band(seen), "unused")
    ax = drawn[0].axes[0]
    (band,) = ax.patches
    corners = band.get_transform().transform(band.get_path().vertices)
    xs = ax.transData.inverted().transform(corners)[:, 0]
    assert min(xs) == pytest.approx(2.4) and max(xs) == pytest.approx(3.6)
    at = {ln.get_marker(): sorted(ln.get_xdata()) for ln in ax.lines if ln.get_marker() in ("x", "o", "*")}
    assert at["x"] == pytest.approx([-4.0, 2.4]) and at["o"] == pytest.approx([3.6]) and at["*"] == pytest.approx([9.5])


def test_small_pngs_only_writes_no_pdf_and_gives_the_settings_back(tmp_path):
    """Reports that commit their figures draw inside figures.small_pngs_only(): a PNG at its
    dpi and no PDF there; after it, the module writes both again at its own dpi."""
    import matplotlib.pyplot as plt
    from engine.analysis import figures
    before = figures.PNG_DPI, figures.SAVE_PDF
    with figures.small_pngs_only(dpi=40):
        figures._save(plt.figure(figsize=(2, 2)), str(tmp_path / "small"))
    figures._save(plt.figure(figsize=(2, 2)), str(tmp_path / "full"))
    assert (figures.PNG_DPI, figures.SAVE_PDF) == before == (150, True)
    assert (tmp_path / "small.png").exists() and not (tmp_path / "small.pdf").exists()
    assert (tmp_path / "full.pdf").exists()
    small, full = (plt.imread(tmp_path / f"{n}.png").shape[0] for n in ("small", "full"))
    assert full / small == pytest.approx(150 / 40, rel=0.02)
