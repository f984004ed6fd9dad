"""postprocess/drift_study.py's statistics on tables of known numbers (no engine: the runs' metrics are its input).

Reference values: means and sample standard deviations (ddof 1) computed by hand below; the settling rule of the
convergence study (the coarsest resolution from which the mean moves to every finer one by less than the larger
seed standard deviation of the two).
"""
import importlib.util
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("drift_study", ROOT / "postprocess" / "drift_study.py")
study = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(study)


def _table(values: dict) -> pd.DataFrame:
    """Rows (diameters, seed, value of every metric) from {diameters: [one value per seed]}."""
    rows = []
    for d, per_seed in values.items():
        for seed, v in enumerate(per_seed, start=1):
            rows.append({"cell": "base", "diameters": d, "domain": 15.5, "seed": seed,
                         **{k: v for k, _, _ in study.METRICS}})
    return pd.DataFrame(rows)


def test_summary_gives_mean_standard_deviation_and_seed_count():
    s = study.summary(_table({4: [10.0, 12.0, 14.0]}), ["cell"])
    row = s.iloc[0]
    assert row["ejected_mass_mean"] == pytest.approx(12.0)
    assert row["ejected_mass_std"] == pytest.approx(2.0)          # sqrt(((-2)^2 + 0 + 2^2) / 2)
    assert row["seeds"] == 3


@pytest.mark.parametrize("values, settled", [
    ({4: [10.0, 12.0, 14.0], 6: [11.0, 13.0, 15.0], 8: [11.5, 12.5, 13.5]}, 4),     # moves by 1 and 0.5 < std 2
    ({4: [10.0, 10.2, 10.4], 6: [15.0, 15.2, 15.4], 8: [15.1, 15.3, 15.5]}, 6),     # 4 -> 6 moves 5 >> std 0.2
    ({4: [10.0, 10.1, 10.2], 6: [15.0, 15.1, 15.2], 8: [20.0, 20.1, 20.2]}, None),  # never settles
])
def test_the_resolution_a_metric_settles_from(values, settled):
    s = study.summary(_table(values), ["diameters", "domain"])
    assert study.settled_from(s, "ejected_mass") == settled


def test_one_seed_per_resolution_never_counts_as_settled():
    # no seed scatter to compare with: the rule cannot say the metric stopped moving
    s = study.summary(_table({4: [10.0], 6: [10.0], 8: [10.0]}), ["diameters", "domain"])
    assert np.isnan(s.ejected_mass_std).all()
    assert study.settled_from(s, "ejected_mass") is None


def _cells(values: dict, boundary: str = "dead") -> pd.DataFrame:
    """Rows of study cells (4 diameters, 15.5 m) from {cell: [ejected mass per seed]}, on `boundary` but where the
    cell's name begins with another (dead-<cell>, spring-<cell>; ext<share>-<cell>: springs at share of 2 G / r)."""
    rows = []
    for cell, per_seed in values.items():
        on = next((b for b in ("dead", "spring") if cell.startswith(b + "-")), boundary)
        exterior = re.match(r"ext([0-9.]+)-", cell)
        on = "spring" if exterior else on
        for seed, v in enumerate(per_seed, start=1):
            rows.append({"cell": cell, "boundary": on, "exterior": float(exterior[1]) if exterior else 1.0, "diameters": 4, "domain": 15.5, "seed": seed, "failure_depth_bound": 4.0,
                         "density": 2700.0, "impedance": 8.0e6, "edge_length": 0.25, "tensile_strength": 0.29e6,
                         "lateral": 0.28, "ucs": 37e6, "sxx": 10e6, "syy": 10e6,
                         **{k: v for k, _, _ in study.METRICS}})
    return pd.DataFrame(rows)


def test_sec_5_4_trend_counts_a_step_only_beyond_the_combined_seed_scatter():
    # PPV 2 m/s: 20 -> 40 Hz falls by 20 with std 2 and 2 (band 2.83): "down"; 40 -> 60 Hz falls by 2: "within scatter"
    # PPV 1 m/s: one seed per cell, no scatter to judge by; PPV 3 m/s: one cell of three, no line
    s = study.summary(_cells({"v2-f20": [38.0, 40.0, 42.0], "base": [18.0, 20.0, 22.0], "v2-f60": [16.0, 18.0, 20.0],
                              "v1-f20": [5.0], "v1-f40": [6.0], "v1-f60": [7.0], "v3-f20": [1.0, 2.0]}), ["cell"])
    lines = study.frequency_trend(s)
    assert len(lines) == 2
    assert lines[0].startswith("- PPV 1 m/s") and lines[0].endswith("(one seed, then one seed)")
    assert lines[1].startswith("- PPV 2 m/s, 20 -> 40 -> 60 Hz: 40 ± 2 -> 20 ± 2 -> 18 ± 2") and lines[1].endswith("(down, then within scatter)")


def test_the_steps_paired_by_seed_see_a_shift_the_seed_scatter_hides():
    # every seed's 60 Hz cell is its 40 Hz cell + 3: unpaired, a step of 3 inside the cells' scatter of 10; paired,
    # differences 3, 3, 3 (std 0): "up". 20 -> 40: differences +10, -10 (seed 3 missing at 20 Hz): mean 0, "within scatter"
    table = _cells({"v2-f20": [0.0, 30.0], "base": [10.0, 20.0, 30.0], "v2-f60": [13.0, 23.0, 33.0]})
    s = study.summary(table, ["cell"])
    assert study.frequency_trend(s)[0].endswith("(within scatter, then within scatter)")
    assert study.paired_steps(table) == ["  - paired by seed at PPV 2 m/s: 20 -> 40 Hz +0 ± 14 over 2 seeds (within "
                                         "scatter); 40 -> 60 Hz +3 ± 0 over 3 seeds (up)"]


def test_the_ppv_steps_walk_the_grid_at_one_frequency():
    # 40 Hz: PPV 1 -> 2 (base) -> 3 rises by 10 then 1 (std 1 each, band 1.41): "up", then "within scatter"; paired,
    # seed by seed +10, +10 and +1, +1 (std 0): "up", "up"; 20 and 60 Hz lack cells: no line. In f, PPV 1's 20 and 40 Hz
    # cells: 1 ± 0 -> 6 ± 1.4 is "up", its 60 Hz cell missing
    table = _cells({"v1-f40": [5.0, 7.0], "base": [15.0, 17.0], "v3-f40": [16.0, 18.0], "v1-f20": [1.0, 1.0]})
    s = study.summary(table, ["cell"])
    assert study.ppv_trend(s) == ["- 40 Hz, PPV 1 -> 2 -> 3 m/s: 6 ± 1.4 -> 16 ± 1.4 -> 17 ± 1.4 (up, then within scatter)"]
    assert study.ppv_paired_steps(table) == ["  - paired by seed at 40 Hz: 1 -> 2 m/s +10 ± 0 over 2 seeds (up); "
                                             "2 -> 3 m/s +1 ± 0 over 2 seeds (up)"]
    assert study.frequency_trend(s) == ["- PPV 1 m/s, 20 -> 40 -> 60 Hz: 1 ± 0 -> 6 ± 1.4 -> - (up, then no cell)"]


def test_a_row_of_the_grid_with_a_missing_cell_shows_the_steps_it_has():
    # 60 Hz: PPV 1 and 2 over two seeds, PPV 3 not run: the step 1 -> 2 judged, 2 -> 3 "no cell"; 40 Hz: PPV 1 and
    # 3 only, no step between neighbours: the means shown, no paired line
    table = _cells({"v1-f60": [1.0, 2.0], "v2-f60": [11.0, 12.0], "v1-f40": [1.0], "v3-f40": [3.0]})
    s = study.summary(table, ["cell"])
    assert study.ppv_trend(s) == ["- 40 Hz, PPV 1 -> 2 -> 3 m/s: 1 -> - -> 3 (no cell, then no cell)",
                                  "- 60 Hz, PPV 1 -> 2 -> 3 m/s: 1.5 ± 0.71 -> 11.5 ± 0.71 -> - (up, then no cell)"]
    assert study.ppv_paired_steps(table) == ["  - paired by seed at 60 Hz: 1 -> 2 m/s +10 ± 0 over 2 seeds (up)"]


def test_the_study_restates_sec_5_4_on_each_of_its_quantities(tmp_path):
    # the three PPV 2 cells over two seeds: one trend line per restated quantity, none for the missing PPVs
    table = _cells({"v2-f20": [3.0, 5.0], "base": [8.0, 10.0], "v2-f60": [20.0, 22.0], "v1-f20": [1.0, 1.0]})
    study.study(table, tmp_path, diameters=4)
    md = (tmp_path / "drift_study.md").read_text()
    assert md.count("- PPV 2 m/s, 20 -> 40 -> 60 Hz: 4 ± 1.4 -> 9 ± 1.4 -> 21 ± 1.4 (up, then up)") == len(study.THESIS_KEYS)
    assert "no PPV of the grid" not in md
    assert [line for line in md.splitlines() if line.startswith("- PPV 1 m/s, ")] == [study.incident_pulses(8e6, 2700.0, 0.25, 0.29e6)[0]]
    assert "- PPV 2 m/s: peak 64 MPa against a UCS of 37.0 MPa; above it for " in md   # 20 + (3 - 0.28) 8 x 2 MPa
    for key, unit, label in study.METRICS:
        assert (f"\n{label} ({unit}):\n" in md or f"\n{label}:\n" in md) == (key in study.THESIS_KEYS)


def test_the_walls_overstress_lasts_the_share_of_the_pulse_a_sampled_pulse_gives():
    # Eq. 10's pulse sampled finely: the time 3 sv - sh spends above the UCS, counted, against the closed form; and
    # the two ends: a wall over its UCS before the pulse (the whole pulse) and one the peak never reaches (0)
    sxx, syy, impedance, lateral, ucs = 10e6, 10e6, 8.0e6, 0.28, 37e6
    for ppv, f in ((1.0, 20.0), (2.0, 40.0), (3.0, 60.0)):
        t = (np.arange(200000) + 0.5) / (200000 * f)
        v = 0.5 * ppv * (1 - np.cos(2 * np.pi * f * t))
        hoop = 3 * (syy + impedance * v) - (sxx + lateral * impedance * v)
        peak, above = study.wall_overstress(sxx, syy, impedance, lateral, ucs, ppv, f)
        assert peak == pytest.approx(hoop.max(), rel=1e-6)
        assert above == pytest.approx(np.count_nonzero(hoop > ucs) / (200000 * f), rel=1e-4)
    assert study.wall_overstress(10e6, 20e6, impedance, lateral, ucs, 1.0, 40.0)[1] == 1 / 40.0   # 3 syy - sxx = 50 MPa
    assert study.wall_overstress(sxx, syy, impedance, lateral, ucs, 0.5, 40.0)[1] == 0.0          # peak 30.7 MPa


def test_the_incident_pulse_energy_is_the_integral_of_its_power():
    # Eq. 10's pulse at PPV 2 m/s, 20 Hz: rho Cp v(t)^2 integrated numerically over 0..1/f against the closed form
    impedance, ppv, f = 8.0e6, 2.0, 20.0
    n = 20000
    t = np.arange(n) / (n * f)                      # the rectangle rule, exact to rounding for a periodic integrand
    v = 0.5 * ppv * (1 - np.cos(2 * np.pi * f * t))
    energy = np.sum(impedance * v ** 2) / (n * f) / 1e3                  # kJ/m2
    line = study.incident_pulses(impedance, 2700.0, 0.25, 0.29e6)[1]
    assert line.startswith("- PPV 2 m/s")
    assert f"peak acceleration {np.pi * f * ppv:.0f} ->" in line          # Eq. 11: PPV pi f
    assert f"energy {energy:.0f} ->" in line
    # the 1D skin: 2 pi f PPV rho L = 2 pi 20 2 2700 0.25 = 170 kPa < 0.29 MPa at 20 Hz, 339 and 509 above it
    assert line.endswith("threshold 170 -> 339 -> 509 kPa against T = 0.29 MPa: ejects at 40, 60 Hz")


def test_the_wall_share_and_the_depth_bound_on_a_hand_built_run(tmp_path):
    # a unit circle's outline at the centre of a 10 m square; bonds with midpoints 0.5 m outside it: broken by the
    # wave, intact, broken in the static stages, excavated (state -1); one 1.9 m outside, broken by the wave; one
    # 3.5 m outside (0.5 m from the boundary: nearer the boundary), intact. Standing near the wall when the wave came: the
    # first two, one of them broken by it -> 1/2 (within 3 m: 2 of 3). The depth bound: the farthest standing bond
    # nearer the opening than the boundary, the one 1.9 m out
    theta = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    line = np.column_stack([5 + np.cos(theta), 5 + np.sin(theta)])
    (tmp_path / "params.json").write_text(json.dumps({"outline": line.ravel().tolist(),
                                                      "case": {"sample": {"width": 10.0, "height": 10.0}}}))
    mid = [6.5, 6.5, 6.5, 6.5, 7.9, 9.5]
    xy = np.array([[x, 5 + dy] for x in mid for dy in (-0.01, 0.01)])
    pd.DataFrame({"x_excavated": xy[:, 0], "y_excavated": xy[:, 1]}).to_csv(tmp_path / "static.csv", index=False)
    pd.DataFrame({"i": range(0, 12, 2), "j": range(1, 12, 2), "state": [1, 0, 1, -1, 2, 0],
                  "stage": [2, 0, 1, 0, 2, 0]}).to_csv(tmp_path / "bonds.csv", index=False)
    share, bound = study.wall_damage(tmp_path)
    assert share == pytest.approx(0.5)
    assert bound == pytest.approx(1.9, abs=1e-4)
    assert study.wall_damage(tmp_path, skin=3.0)[0] == pytest.approx(2 / 3)


def test_the_depth_note_counts_the_runs_at_their_bound():
    table = pd.DataFrame({"domain": [15.5, 15.5, 25.0], "dynamic_failure_depth": [3.75, 2.0, 6.55],
                          "failure_depth_bound": [3.80, 3.80, 6.59]})
    note = study.depth_bound_note(table)
    assert "3.80 m in the 15.5 m square, 6.59 m in the 25 m square" in note
    assert "2 of 3 runs lie within 0.1 m" in note and "measures the domain" in note


def test_every_field_reference_names_its_source_and_how_it_was_read():
    from rockdyn import references
    entries = [e for group in references.field().values() for e in group.values()]
    assert len(entries) >= 6
    for e in entries:
        assert e["citation"] and e["where"] and e["quote"] and ("read" in e or "via" in e)
        assert e["confidence"] in ("A", "B", "C") and (e["confidence"] != "C" or "via" in e)


def test_the_waves_own_damage_is_each_cell_less_its_no_wave_baseline_paired_by_seed(tmp_path):
    # every metric = the value given: PPV 1 at 40 Hz over seeds 1-3 against nowave-f40 over seeds 1-2: differences
    # 10 - 4 = 6 and 20 - 8 = 12 (mean 9, sd 4.2426), seed 3 unpaired; drift.toml's cell (PPV 2, 40 Hz) on seed 1 only:
    # 50 - 4 = 46; PPV 1 at 20 Hz has no 20 Hz baseline: no line
    table = _cells({"v1-f40": [10.0, 20.0, 30.0], "nowave-f40": [4.0, 8.0], "base": [50.0], "v1-f20": [1.0, 2.0]})
    lines = study.wave_own(table)
    assert len(lines) == 2
    assert lines[0].startswith("- PPV 1 m/s, 40 Hz (against nowave-f40, seeds 1, 2): dynamic broken bonds 9 ± 4.2; ")
    assert lines[0].endswith("; ejected mass 9 ± 4.2 t/m")
    assert lines[1].startswith("- PPV 2 m/s, 40 Hz (against nowave-f40, seed 1): dynamic broken bonds 46; ")
    study.study(table, tmp_path, diameters=4)
    md = (tmp_path / "drift_study.md").read_text()
    assert "**The wave's own damage**" in md and lines[0] in md
    study.study(table[~table.cell.str.startswith("nowave")], tmp_path, diameters=4)
    assert "wave's own damage" not in (tmp_path / "drift_study.md").read_text()


def test_a_flagged_cell_says_where_its_damage_began(tmp_path):
    # break fronts built by hand (rockdyn.analysis.drift.break_front's form): the far field breaking only in the
    # last three eighths is damage spread from the opening; above the flag from the first eighth, the wave's own
    times = [0.01 * (k + 1) for k in range(8)]
    spread = {"time": times, "depth_median": [0.5] * 8, "far_field_share": [0.0, 0.0, 0.1, 0.2, 0.2, 0.4, 0.8, 0.9]}
    wave = dict(spread, far_field_share=[0.5] * 8)
    assert study.damage_origin(spread) == ("spread from the opening: the far field's share 0.00 in the first eighth, "
                                           "above 25% from the sixth eighth on (at 60 ms)")
    assert study.damage_origin(wave) == "the wave broke the far field from the first eighth of the breaks"
    assert study.damage_origin(dict(spread, far_field_share=[0.1] * 8)) == "near the opening throughout"
    assert study.damage_origin({"time": [], "depth_median": [], "far_field_share": []}) == "too few breaks"
    table = _cells({"base": [0.5, 0.6, 0.7], "v1-f40": [0.01, 0.02]})          # far-field share = the value: base flagged
    table["front"] = [spread, wave, None, spread, spread]                       # seed 3 of base: a run without one
    study.study(table, tmp_path, diameters=4)
    md = (tmp_path / "drift_study.md").read_text()
    assert "so the square bounds it): base." in md
    assert f"- base, seed 1: {study.damage_origin(spread)}\n- base, seed 2: {study.damage_origin(wave)}\n" in md
    assert "v1-f40, seed" not in md and "base, seed 3" not in md


def test_each_spring_cell_is_paired_with_its_dead_load_cell_by_seed(tmp_path):
    # every metric = the value given, static_work = 1000 x it (J/m, shown in kJ/m): v1-f20 on both boundaries over
    # seeds 1-2, the spring cell's seed 3 without a dead-load run (no line), base on the dead load only (no line)
    table = _cells({"v1-f20": [100.0, 200.0], "spring-v1-f20": [10.0, 20.0, 30.0], "base": [5.0]})
    table["static_work"] = 1000.0 * table.ejected_mass
    lines = study.boundary_effect(table)
    assert lines == ["- v1-f20, seed 1, dead load -> spring: broken bonds 100 -> 10; far-field share 100.00 -> 10.00; "
                     "ejected t/m 100.00 -> 10.00; static forces' work kJ/m 100 -> 10",
                     "- v1-f20, seed 2, dead load -> spring: broken bonds 200 -> 20; far-field share 200.00 -> 20.00; "
                     "ejected t/m 200.00 -> 20.00; static forces' work kJ/m 200 -> 20"]
    study.study(table, tmp_path, diameters=4)
    md = (tmp_path / "drift_study.md").read_text()
    assert "**The boundary as a loading system**" in md and lines[1] in md
    study.study(table[~table.cell.str.startswith("spring")], tmp_path, diameters=4)
    assert "loading system" not in (tmp_path / "drift_study.md").read_text()
    # the other naming, cells on the spring boundary beside dead-<cell> twins: the same lines (each run's own
    # boundary says which value is the dead load's)
    table = _cells({"dead-v1-f20": [100.0, 200.0], "v1-f20": [10.0, 20.0, 30.0], "dead-base": [5.0]}, "spring")
    table["static_work"] = 1000.0 * table.ejected_mass
    assert study.boundary_effect(table) == lines
    study.study(table, tmp_path, diameters=4)
    md = (tmp_path / "drift_study.md").read_text()
    assert f"the cells on {study.BOUNDARIES['spring']}, the dead-/spring-<cell> rows" in md and lines[1] in md
    assert f"Cells where more than {study.FAR_FIELD_FLAG:.0%} of the wave's breaks" in md
    # a damaged exterior beside them (ext0.7-<cell>: the springs at 0.7 of 2 G / r, on seed 2 only): after the dead
    # load's lines, the intact exterior's value -> the damaged one's
    table = _cells({"dead-v1-f20": [100.0, 200.0], "v1-f20": [10.0, 20.0, 30.0], "ext0.7-v1-f20": [np.nan, 60.0]}, "spring")
    table = table[table.ejected_mass.notna()]
    table["static_work"] = 1000.0 * table.ejected_mass
    assert study.boundary_effect(table) == lines + [
        "- v1-f20, seed 2, intact exterior -> 0.7 of its stiffness: broken bonds 20 -> 60; far-field share 20.00 -> "
        "60.00; ejected t/m 20.00 -> 60.00; static forces' work kJ/m 20 -> 60"]


def test_the_study_figure_draws_each_cell_at_its_frequency_and_the_twins_beside(tmp_path):
    # every metric = the value given: PPV 2 m/s at 20 / 40 (base) / 60 Hz over two seeds (means 4, 9, 21), PPV 1 at
    # 40 Hz one seed (5), dead-load twins of PPV 2 at 20 and 40 Hz (means 7, 12), k2 beside the base at 40 Hz (30)
    table = _cells({"v2-f20": [3.0, 5.0], "base": [8.0, 10.0], "v2-f60": [20.0, 22.0], "v1-f40": [5.0],
                    "dead-v2-f20": [6.0, 8.0], "dead-base": [11.0, 13.0], "k2": [29.0, 31.0]}, "spring")
    table["static_work"] = 0.0
    study.study(table, tmp_path, diameters=4)
    assert (tmp_path / "fig_drift_study.png").stat().st_size > 0
    fig = study.study_figure(table, study.summary(table, ["cell"]), tmp_path, "")
    panel = fig.axes[list(study.STUDY_FIGURE_KEYS).index("ejected_mass")]
    drawn = {c.get_label(): (list(c.lines[0].get_xdata()), list(c.lines[0].get_ydata())) for c in panel.containers}
    assert drawn["PPV 2 m/s"] == ([20.0, 40.0, 60.0], pytest.approx([4.0, 9.0, 21.0]))
    assert drawn["PPV 1 m/s"] == ([40.0], [5.0])
    assert drawn["PPV 2 m/s, dead twin"] == (pytest.approx([19.4, 39.4]), pytest.approx([7.0, 12.0]))
    assert drawn["k2 (PPV 2 m/s, 40 Hz)"][1] == [30.0]
    assert "PPV 3 m/s" not in drawn and "PPV 1 m/s, dead twin" not in drawn
    # a table of twins alone has no grid to draw: no figure, and none left from before
    study.study(table[table.cell.str.startswith("dead-")], tmp_path, diameters=4)
    assert not (tmp_path / "fig_drift_study.png").exists()


def test_the_rock_beside_the_sides_is_tabled_per_cell_with_its_seed_scatter(tmp_path):
    # drift_study.py exterior: each run's side_rock (its metrics.json's here), mean ± sd (ddof 1) per cell and boundary:
    # G ratios 0.6 / 0.7 / 0.8 -> 0.7 ± 0.1
    table = _cells({"v2-f20": [1.0, 2.0, 3.0], "ext0.7-v2-f20": [1.0]}, "spring")
    table["tag"] = [f"{c}-d4-w15-s{s}" for c, s in zip(table.cell, table.seed)]
    for tag, g in zip(table.tag, (0.6, 0.7, 0.8, 0.9)):
        run = tmp_path / "runs" / "lammps" / "drift-paper-rock" / tag
        run.mkdir(parents=True)
        side = {"shear": g, "constrained": g - 0.05, "shear_min": g - 0.1, "broken_share": 1 - g}
        (run / "metrics.json").write_text(json.dumps({"side_rock": side}))
    study.exterior(table, tmp_path / "runs", "lammps", tmp_path, diameters=4)
    md = (tmp_path / "drift_exterior.md").read_text()
    assert "| v2-f20 | spring | 1 | 0.7 ± 0.1 | 0.65 ± 0.1 | 0.6 ± 0.1 | 0.3 ± 0.1 | 3 |" in md, md
    assert "| ext0.7-v2-f20 | spring | 0.7 | 0.9 | 0.85 | 0.8 | 0.1 | 1 |" in md, md
