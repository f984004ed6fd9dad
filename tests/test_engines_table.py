"""postprocess/engines.py's comparison of the drift on both engines, on numbers of known statistics (no engine).

Reference values: Student's t quantile t(0.975, 3) = 3.182446 (any statistics table, e.g. NIST/SEMATECH
e-Handbook, Table 1.3.6.7.2); mean and sample standard deviation (ddof 1) of the differences by hand below.
"""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("engines_table", ROOT / "postprocess" / "engines.py")
engines = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(engines)


def test_paired_difference_against_hand_values():
    lammps, yade = [11.0, 22.0, 33.0, 44.0], [10.0, 20.0, 30.0, 40.0]     # differences 1, 2, 3, 4
    mean, half = engines.paired_difference(lammps, yade)
    sd = np.sqrt(((1 - 2.5) ** 2 + (2 - 2.5) ** 2 + (3 - 2.5) ** 2 + (4 - 2.5) ** 2) / 3)      # 1.2910
    assert mean == pytest.approx(2.5, rel=1e-12)
    assert half == pytest.approx(3.182446 * sd / 2, rel=1e-5)
    assert abs(mean) > half                                                # 2.5 against 2.05: the offset is seen


def test_a_constant_offset_is_a_difference_and_noise_is_not():
    yade = np.array([1009.0, 1244.0, 900.0, 1100.0])
    _, half = engines.paired_difference(yade + 5.0, yade)                  # the same offset on every sample
    assert half == pytest.approx(0.0, abs=1e-9)                            # -> any nonzero mean fails the check
    mean, half = engines.paired_difference(yade + np.array([200.0, -150.0, 100.0, -120.0]), yade)
    assert abs(mean) <= half                                               # forks of both signs: no difference shown


def test_one_sample_is_refused():
    with pytest.raises(ValueError, match="at least 2 samples"):
        engines.paired_difference([1.0], [2.0])
