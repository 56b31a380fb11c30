"""Unit parsing at the boundary, including the errors."""

import math

import pytest

from insdesign.core.format import format_quantity
from insdesign.core.units import UnitError, parse_quantity, to_unit

D = math.pi / 180


@pytest.mark.parametrize("text, unit, si", [
    ("0.01 deg/h", "deg/h", 0.01 * D / 3600),
    ("0.002 deg/sqrt(h)", "deg/sqrt(h)", 0.002 * D / 60),
    ("100 ug", "ug", 100e-6 * 9.80665),
    ("50 ppm", "ppm", 50e-6),
    ("20 arcsec", "arcsec", 20 * D / 3600),
    ("0.05 kg*m^2", "kg*m^2", 0.05),
    ("0.4 N*m", "N*m", 0.4),
    ("6 deg/s", "deg/s", 6 * D),
    ("3 h", "s", 10800.0),
    ("1 nmi/h", "m/s", 1852 / 3600),
    ("-1.5e-3 rad/s", "deg/h", -1.5e-3),
    ("25 ug/sqrt(Hz)", "m/s/sqrt(h)", 25e-6 * 9.80665),
    ("2 deg/s**2", "rad/s^2", 2 * D),
    ("0.5 %", "ppm", 5e-3),
    ("1e-3 N*m*s/rad", "N*m*s/rad", 1e-3),
    ("2 (m/s)/sqrt(h)", "m/s/sqrt(h)", 2 / 60),
])
def test_parse(text, unit, si):
    assert parse_quantity(text, unit) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("text, unit, si", [
    ("1 kHz", "Hz", 1e3),                 # issue 14: "1 kHz" was not accepted
    ("2.5 MHz", "Hz", 2.5e6),
    ("1 GHz", "Hz", 1e9),
    ("50 mHz", "Hz", 0.05),
    ("200 us", "s", 2e-4),
    ("3 ns", "s", 3e-9),
    ("4 ms", "s", 4e-3),
    ("5 um", "m", 5e-6),
    ("7 nm", "m", 7e-9),
    ("400 mN*m", "N*m", 0.4),
    ("2 kN*m", "N*m", 2e3),
    ("30 uN*m", "N*m", 3e-5),
    ("150 mW", "W", 0.15),
    ("1.5 kW", "W", 1.5e3),
    ("2 kJ", "J", 2e3),
    ("9 mJ", "J", 9e-3),
    ("20 nrad", "rad", 2e-8),
    ("100 \u00b5g", "ug", 100e-6 * 9.80665),   # the micro sign
    ("100 \u03bcg", "ug", 100e-6 * 9.80665),   # the Greek mu
    ("5 \u00b5rad", "rad", 5e-6),
    ("10 \u00b5s", "s", 1e-5),
    ("25 \u00b5g/sqrt(Hz)", "m/s/sqrt(h)", 25e-6 * 9.80665),
    ("1 kHz*s", "1", 1e3),
])
def test_si_prefixes(text, unit, si):
    assert parse_quantity(text, unit) == pytest.approx(si, rel=1e-14)


@pytest.mark.parametrize("text, unit, si", [
    ("1 kg*m^2", "kg*m^2", 1.0),          # kg is the kilogram, not kilo-g
    ("1 mg", "ug", 1e-3 * 9.80665),       # mg is milli-g (gravity)
    ("1 min", "s", 60.0),
    ("1 mm", "m", 1e-3),
    ("1 nmi", "m", 1852.0),
])
def test_prefixes_do_not_shadow_named_units(text, unit, si):
    assert parse_quantity(text, unit) == pytest.approx(si, rel=1e-15)


@pytest.mark.parametrize("text, match", [
    ("1 kHZ", r"^unknown unit 'kHZ' in 'kHZ'\.$"),
    ("1 khz", r"^unknown unit 'khz' in 'khz'\.$"),
    ("1 Mg", r"^unknown unit 'Mg' in 'Mg'\. Did you mean 'g'\?$"),
    ("1 kdeg", r"^unknown unit 'kdeg' in 'kdeg'\. Did you mean 'deg'\?$"),
])
def test_prefixes_only_where_they_fit(text, match):
    with pytest.raises(UnitError, match=match):
        parse_quantity(text, "1")


def test_round_trip_format():
    x = parse_quantity("0.0123 deg/h", "deg/h")
    assert format_quantity(x, "deg/h") == "0.0123 deg/h"
    assert to_unit(x, "arcsec/s") == pytest.approx(0.0123, rel=1e-12)  # deg/h == arcsec/s


@pytest.mark.parametrize("text, unit, match", [
    ("0.01 m/h", "deg/h", "is a speed.*angular rate"),
    ("0.01 dg/h", "deg/h", "unknown unit 'dg'.*Did you mean 'deg'"),
    ("0.01", "deg/h", "has no unit"),
    ("fast", "deg/s", "cannot read"),
    ("nan deg/h", "deg/h", "not a finite"),
    ("inf N*m", "N*m", "not a finite"),
    ("1 deg/s^x", "deg/s", "exponent"),
    ("1 deg/sqrt(h", "deg/sqrt(h)", "ends too early|missing"),
    ("3 kg", "s", "mass|kg"),
])
def test_errors_name_the_problem(text, unit, match):
    with pytest.raises(UnitError, match=match):
        parse_quantity(text, unit, key="some.key")


def test_error_names_the_key_and_expected_unit():
    with pytest.raises(UnitError) as exc:
        parse_quantity("0.4 kg*m^2", "N*m", key="turntable.max_torque")
    msg = str(exc.value)
    assert "turntable.max_torque" in msg and "'0.4 kg*m^2'" in msg and "N*m" in msg


def test_bare_numbers():
    assert parse_quantity(0.25, "ppm") == 0.25  # dimensionless may be bare
    assert parse_quantity(0, "deg") == 0.0       # zero needs no unit
    with pytest.raises(UnitError, match="no unit"):
        parse_quantity(3, "h", key="mission.duration")
    with pytest.raises(UnitError):
        parse_quantity(True, "h")
