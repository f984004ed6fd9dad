"""The code-neutral model (rockdyn.model, issue 11 sec. 3): what a kind builds from a case is the sample's
particles and bonds, its named groups and run control, and it survives params.json exactly. No YADE."""
import json

import numpy as np
import pytest

from rockdyn import load_case, materials
from rockdyn.cases import bar2d, static, wave1d
from rockdyn.model import Dashpot, ForceTable, Model, Periodic, Recorder, ServoWalls, Velocity

SMALL = ["sample.width=0.4", "sample.height=0.8", "sample.porosity=0.19"]


@pytest.fixture(scope="module")
def triaxial():
    case = load_case("triaxial", SMALL)
    spec = static.spec(case)
    return case, spec["model"], spec["_sample"]


def test_static_model_holds_the_sample(triaxial):
    case, model, sample = triaxial
    p = case.params
    n = sample.x.size
    assert model.dim == 2 and model.particles.positions.shape == (n, 2)
    assert np.array_equal(model.particles.positions, np.column_stack([sample.x, sample.y]))
    assert np.array_equal(model.particles.radius, sample.r) and np.array_equal(model.particles.cell, sample.cell)
    rock = materials.elastic(p["material"]["rock"], "material.rock")
    volume = np.pi * sample.r ** 2 * p["sample"]["thickness"]
    assert np.allclose(model.particles.mass, rock["density"] / (1 - sample.stats["porosity"]) * volume, rtol=1e-14)
    assert np.allclose(model.particles.inertia, 0.5 * model.particles.mass * sample.r ** 2, rtol=1e-14)
    table = materials.bond_table(sample, materials.micro(p["material"]["micro"], p["material"]["override"]),
                                 p["sample"]["thickness"])
    assert np.array_equal(model.bonds.pairs, sample.bonds) and np.array_equal(model.bonds.joint, sample.joint)
    assert set(model.bonds.law) == {"kn", "ks", "tensile", "cohesion", "tan_friction"}
    for k, v in model.bonds.law.items():
        assert np.array_equal(v, table[k]), k
    assert set(model.groups) == {"bottom_grip", "top_grip", "left_edge", "right_edge"}
    assert all(ids.size > 0 and ids.max() < n for ids in model.groups.values())
    # grips move apart (here together: compression); confinement held by servo walls
    bottom, top = model.of_type("loads", Velocity)
    assert np.array_equal(bottom.ids, model.groups["bottom_grip"]) and bottom.velocity[1] > 0 > top.velocity[1]
    (walls,) = model.of_type("loads", ServoWalls)
    assert walls.stress == p["test"]["confinement"] and walls.positions[0] < sample.x.min() < sample.x.max() < walls.positions[1]
    assert model.run.dt == pytest.approx(p["run"]["dt_safety"] * model.run.dt_critical, rel=1e-15)


def test_direct_tension_has_no_servo_walls():
    model = static.build(load_case("direct-tension", SMALL))
    assert not model.of_type("loads", ServoWalls)
    bottom, top = model.of_type("loads", Velocity)
    assert bottom.velocity[1] < 0 < top.velocity[1]


def _assert_same(a, b, where="model"):
    """Equal values and types, arrays equal in dtype, shape and every bit."""
    if isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape, where
        assert a.tobytes() == b.tobytes(), where
    elif isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), where
        for k in a:
            _assert_same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f"{where}[{k}]")
    elif hasattr(a, "__dataclass_fields__"):
        assert type(a) is type(b), where
        for k in a.__dataclass_fields__:
            _assert_same(getattr(a, k), getattr(b, k), f"{where}.{k}")
    else:
        assert type(a) is type(b) and a == b, where


def test_json_round_trip_is_exact(triaxial):
    _, model, _ = triaxial
    back = Model.from_json(json.loads(json.dumps(model.to_json())))
    _assert_same(model, back)
    assert back.to_json() == model.to_json()


def test_bar2d_model_round_trips_with_its_loads_and_boundaries():
    case = load_case("wavespeed-p", ["sample.width=1.0", "sample.height=0.3", "bar.gauges.near=0.3", "bar.gauges.far=0.7",
                                     "run.frames=2"])
    model = bar2d.build(case)
    (source,) = model.of_type("loads", ForceTable)
    assert np.array_equal(source.ids, model.groups["left_band"]) and source.forces.max() > 0
    left, right = model.of_type("boundaries", Dashpot)
    assert np.array_equal(right.ids, model.groups["right_band"]) and np.all(left.coefficient > 0)
    (cell,) = model.of_type("boundaries", Periodic)
    assert cell.lengths[1] == case.params["sample"]["height"]
    gauges, frames = model.of_type("recorders", Recorder)
    assert gauges.groups == ["near", "far"] and all(model.groups[g].size for g in gauges.groups) and frames.times.size == 2
    _assert_same(model, Model.from_json(json.loads(json.dumps(model.to_json()))))


def test_wave1d_model_is_the_lattice():
    # S wave across a joint: the far node is laid apart and bonded by hand (a remote bond)
    case = load_case("joint-s")
    lat = wave1d.lattice(case)
    model = wave1d.build(case)
    n = len(lat["nodes"]["x"])
    assert model.dim == 2 and model.particles.positions.shape == (n, 2) and model.particles.blocked == "xzXYZ"
    assert np.array_equal(model.particles.positions[:, 0], lat["nodes"]["x"])
    assert np.array_equal(model.particles.mass, lat["nodes"]["mass"])
    assert np.array_equal(model.bonds.pairs, np.column_stack([np.arange(n - 1), np.arange(1, n)]))
    k = lat["joint"]["bond"]
    assert np.flatnonzero(model.bonds.joint).tolist() == [k] and model.extra["remote"] == [k]
    assert model.bonds.law["kn"][k] == 0.0 and model.bonds.law["ks"][k] == lat["bonds"][k]["ks"]
    assert np.array_equal(model.groups["block"], np.arange(k + 1, n))
    (dashpot,) = model.boundaries
    assert dashpot.ids.tolist() == [0, n - 1]
    _assert_same(model, Model.from_json(json.loads(json.dumps(model.to_json(), allow_nan=True))))


def test_a_gauge_may_not_take_a_band_name():
    from rockdyn.errors import ConfigError

    with pytest.raises(ConfigError, match="bar.gauges.right_band"):
        load_case("wavespeed-p", ["bar.gauges={near = 2.0, right_band = 6.0}"])


def test_round_trip_catches_a_changed_bit(triaxial):
    _, model, _ = triaxial
    back = Model.from_json(json.loads(json.dumps(model.to_json())))
    back.particles.mass[0] = np.nextafter(back.particles.mass[0], np.inf)
    with pytest.raises(AssertionError):
        _assert_same(model, back)


def test_dimension_follows_the_positions():
    model = static.build(load_case("direct-tension", SMALL))
    assert model.dim == 2
    model.particles.positions = np.column_stack([model.particles.positions, np.zeros(len(model.particles.radius))])
    assert model.dim == 3
