"""Plausibility bounds of the sensor and turntable keys (insdesign.design.plausibility): each
bound holds at its edge and refuses beyond it, the messages name the key, the value, the
range and the likely unit slip, and analysis.allow_implausible insists."""

import math

import numpy as np
import pytest

from insdesign.api import load_design
from insdesign.core.errors import DesignError
from insdesign.core.units import parse_quantity
from insdesign.design import SCHEMA
from insdesign.design.imu_keys import GRADE_NAMES, grade_values
from insdesign.design.plausibility import SENSOR_BANDS, TURNTABLE_BANDS, plausible_range

BOUNDED = [*SENSOR_BANDS, *TURNTABLE_BANDS]
#: the dual-axis indexing scheme's table, on which every turntable key may be set
_BASE = ["turntable.angle_range=unlimited"]


def _load(key, text, *more):
    small = ["rotation.amplitude=1 deg"] if key == "turntable.angle_range" else []
    return load_design(None, [*_BASE, *small, f"{key}={text}", *more])


@pytest.mark.parametrize("key", BOUNDED)
def test_each_bound_holds_at_its_edges_and_refuses_beyond(key):
    unit, lo, hi = plausible_range(key)
    for v in (lo, hi):                           # the edges are plausible
        d = _load(key, f'"{v:.17g} {unit}"')
        assert np.all(np.isclose(np.abs(d[key]), parse_quantity(f"{v!r} {unit}", unit)))
    d = _load(key, f'"0 {unit}"') if key not in ("turntable.inertia",
                                                   "turntable.block_inertia",
                                                   "turntable.max_torque",
                                                   "turntable.max_rate",
                                                   "turntable.max_power",
                                                   "turntable.angle_range",
                                                   "imu.gyro.bias_correlation_time",
                                                   "imu.accel.bias_correlation_time") \
        else None
    assert d is None or np.all(d[key] == 0)      # a zero leaves the term out
    hard = SCHEMA[key].hi
    for v, side in ((hi * 1.5, "beyond"), (lo / 1.5, "below")):
        with pytest.raises(DesignError) as err:
            _load(key, f'"{v:g} {unit}"')
        msg = str(err.value)
        if side == "beyond" and hard is not None and v * parse_quantity(f"1 {unit}", unit) \
                > hard:          # the bound is the schema's hard range (an inertia)
            assert "is out of range: it must be at most" in msg
            continue
        assert msg.startswith(f"{key}: {v:g} {unit}, {side} the plausible ")
        assert f"{lo:g}..{hi:g} {unit}" in msg
        assert "analysis.allow_implausible = true" in msg


@pytest.mark.parametrize("grade", GRADE_NAMES)
def test_every_grade_lies_within_its_own_band(grade):
    """The bands are centred on the grades: each grade's value is inside its band."""
    for key, text in grade_values(grade).items():
        if key not in SENSOR_BANDS:
            continue
        unit, lo, hi = plausible_range(key, grade)
        v = parse_quantity(text, unit) / parse_quantity(f"1 {unit}", unit)
        assert lo <= v <= hi, (grade, key, text)
        load_design(None, [f"imu.grade={grade}"])


def test_a_gyro_bias_in_rad_per_s_names_the_slip():
    with pytest.raises(DesignError) as err:
        load_design(None, ["imu.gyro.bias=0.01 rad/s"])
    assert str(err.value) == (
        "imu.gyro.bias: 0.01 rad/s is 2063 deg/h, beyond the plausible 0.0001..100 deg/h "
        "of any grade (the medium-accuracy grade: 0.003..0.5 deg/h); did you mean "
        "0.01 deg/h? Set analysis.allow_implausible = true to insist")
    # 0.01 rad/s = 0.01 * 180/pi * 3600 deg/h = 2062.65 deg/h (independent arithmetic)
    assert 0.01 * 180 / math.pi * 3600 == pytest.approx(2062.648, abs=1e-3)


def test_an_accelerometer_bias_in_g_names_the_slip():
    with pytest.raises(DesignError) as err:
        load_design(None, ["imu.grade=tactical", "imu.accel.bias=100 g"])
    msg = str(err.value)
    assert msg.startswith("imu.accel.bias: 100 g is 100000000 ug, beyond the plausible "
                          "1..50000 ug of any grade (the tactical grade: 100..50000 ug)")
    assert "did you mean 100 ug?" in msg


def test_one_axis_of_a_list_is_named_with_its_index():
    with pytest.raises(DesignError, match=r"^imu\.gyro\.bias\[2\]: 5 deg/s is 18000 deg/h"):
        load_design(None, ['imu.gyro.bias=["0.01 deg/h", "0.02 deg/h", "5 deg/s"]'])


def test_a_turntable_rate_in_rad_per_s():
    with pytest.raises(DesignError) as err:
        load_design(None, ["turntable.max_rate=20 rad/s"])
    assert str(err.value).startswith(
        "turntable.max_rate: 20 rad/s is 1146 deg/s, beyond the plausible 0.01..1000 deg/s "
        "of a turntable; did you mean 20 deg/s?")


def test_allow_implausible_insists_and_loads_back():
    d = load_design(None, ["imu.gyro.bias=0.01 rad/s", "analysis.allow_implausible=true"])
    assert np.allclose(d.imu.gyro.bias, 0.01)
    assert d.analysis.allow_implausible is True
    text = d.to_toml()
    assert "allow_implausible = true" in text
    # unset by default: not printed, so the digest of every other design is unchanged
    assert "allow_implausible" not in load_design().to_toml()
    with pytest.raises(DesignError, match="expected true or false"):
        load_design(None, ["analysis.allow_implausible=yes"])


def test_a_design_file_is_checked_too(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text('[imu]\ngrade = "navigation-rlg"\naccel.bias = "0.5 g"\n')
    with pytest.raises(DesignError, match=r"imu\.accel\.bias: 0\.5 g is 500000 ug.*"
                                          r"navigation-rlg grade: 1\.\.100 ug"):
        load_design(p)
    p.write_text('[imu]\ngrade = "navigation-rlg"\naccel.bias = "0.5 g"\n'
                 '[analysis]\nallow_implausible = true\n')
    assert load_design(p).imu.accel.bias[0] == pytest.approx(0.5 * 9.80665)
