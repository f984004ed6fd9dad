"""The ejecting block (Sec. 5.4) in YADE and on the checker, against the rigid-block closed form."""
import numpy as np
import pytest

from rockdyn import check_case, load_case, run_case
from rockdyn.cases.wave1d import lattice
from rockdyn.checker.analytic import ejection


def overrides(f, ppv, sigma):
    return [f"input.frequency={f}", f"input.ppv={ppv}", f"joint.tensile_strength={float(sigma)!r}" if np.isfinite(sigma)
            else "joint.tensile_strength=inf", f"run.duration={0.01 + 1.3 / f}"]


def closed(f, ppv, sigma):
    j = lattice(load_case("eject", overrides(f, ppv, 0.0)))["joint"]
    return ejection(f, ppv, sigma, j["block_mass"], j["area"])


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("eject")
    star = closed(60, 3, 0)["threshold"]
    out = {}
    for label, sigma in (("zero", 0.0), ("half", 0.5 * star), ("below", 0.95 * star), ("above", 1.05 * star), ("inf", np.inf)):
        case = load_case("eject", overrides(60, 3, sigma))
        out[label] = (sigma, run_case(case, d / label), check_case(case, d / f"{label}-checker"))
    return out


@pytest.mark.yade
def test_zero_strength_ejects_at_twice_ppv(runs):
    _, y, c = runs["zero"]
    assert y["ejected"] and y["ejection_velocity"] == pytest.approx(6.0, rel=0.03)     # paper Sec. 5.4: 6 m/s
    assert c["ejection_velocity"] == pytest.approx(y["ejection_velocity"], rel=0.01)


@pytest.mark.yade
def test_infinite_strength_free_surface_doubles(runs):
    _, y, c = runs["inf"]
    assert not y["ejected"]
    assert y["free_surface_velocity"] == pytest.approx(6.0, rel=0.01)


@pytest.mark.yade
def test_short_block_follows_the_closed_form(runs):
    sigma, y, c = runs["half"]
    ref = closed(60, 3, sigma)
    assert y["ejection_velocity"] == pytest.approx(ref["velocity"], rel=0.05)
    assert y["block_mass"] * y["acceleration_at_failure"] == pytest.approx(sigma * y["joint_area"], rel=0.05)   # Fig 20
    assert c["ejection_velocity"] == pytest.approx(y["ejection_velocity"], rel=0.01)


@pytest.mark.yade
def test_threshold_within_five_percent_of_closed_form(runs):
    assert runs["below"][1]["ejected"] and not runs["above"][1]["ejected"]
    assert runs["below"][2]["ejected"] and not runs["above"][2]["ejected"]


def checker_threshold(f, ppv, tmp_path):
    """Bisection on the checker to 0.5 % (rockdyn.sweeps)."""
    from rockdyn.sweeps import ejection_threshold
    return ejection_threshold("eject", f, ppv, tmp_path / f"f{f:g}-ppv{ppv:g}", engine="checker", start=1e5)["threshold"]


def test_checker_threshold_linear_in_frequency_and_proportional_to_ppv(tmp_path):
    fs = np.array([20.0, 40.0, 60.0])
    thr = {ppv: np.array([checker_threshold(f, ppv, tmp_path) for f in fs]) for ppv in (1.0, 3.0)}
    for ppv, t in thr.items():
        slope, icpt = np.polyfit(fs, t, 1)
        r2 = 1 - np.sum((t - (slope * fs + icpt)) ** 2) / np.sum((t - t.mean()) ** 2)
        assert r2 >= 0.99
    assert thr[3.0] / thr[1.0] == pytest.approx(np.full(3, 3.0), rel=0.02)
    for f, t in zip(fs, thr[3.0]):            # and the rigid-block closed form holds for this 0.225 m block
        assert t == pytest.approx(closed(f, 3.0, 0.0)["threshold"], rel=0.05)


@pytest.mark.parametrize("length, joint, tol", [(2.025, [], 0.01), (0.225, ["joint.kn=1e16"], 0.005)])
def test_checker_threshold_meets_the_1d_wave_limit(tmp_path, length, joint, tol):
    # references/analytic.md: sigma* = rho C PPV sin(min(2 pi L / lambda, pi/2)); a block longer than lambda/4
    # (2.025 m at 500 Hz) saturates at rho C PPV, far below the rigid block's 2 pi f PPV m / A. The 0.225 m
    # block with a stiff joint: no joint compliance, only the chain's discretisation (measured 0.06 %).
    import math

    from rockdyn.sweeps import ejection_threshold

    t = ejection_threshold("eject", 500.0, 3.0, tmp_path, engine="checker", sets=[f"joint.position={20 - length:.3f}"] + joint)
    limit = t["incident_stress"] * math.sin(min(2 * math.pi * t["block_length"] / t["wavelength"], math.pi / 2))
    assert t["threshold"] == pytest.approx(limit, rel=tol)
    if length > t["wavelength"] / 4:
        assert t["threshold"] < 0.7 * t["rigid_block_threshold"]


@pytest.mark.yade
def test_checker_reports_the_block_and_eq1_as_yade_does(runs):
    # issue 11: the checker's metrics.json lacked `adequacy` and the block keys
    _, y, c = runs["half"]
    for key in ("block_length", "block_mass", "joint_area"):
        assert c[key] == pytest.approx(y[key], rel=1e-9)         # the same block, built independently
    # force at failure: the checker differences its block momentum over one step, YADE fits three records: 1 %
    assert c["block_force_at_failure"] == pytest.approx(y["block_force_at_failure"], rel=0.01)
    assert c["adequacy"]["adequate"] and y["adequacy"]["adequate"]
    assert c["adequacy"]["f_max"] == pytest.approx(y["adequacy"]["f_max"], abs=60 / 256)   # one FFT bin of the YADE path


def test_eject_grid_applies_set(tmp_path):
    # issue 11: `sweep eject-grid --set joint.position=...` was ignored (the case's 0.225 m block came out)
    from rockdyn.sweeps import ejection_grid

    bar = sum(s["length"] for s in load_case("eject").params["bar"]["segments"])
    (m,) = ejection_grid("eject", "60", "3", ["0"], tmp_path, engine="checker", sets=[f"joint.position={bar - 2.025!r}"])
    assert m["block_length"] == pytest.approx(2.025, rel=1e-9)
