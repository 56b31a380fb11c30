"""Design files: strict validation, overrides, grades and the default design."""

import math
import subprocess
import sys

import numpy as np
import pytest

from insdesign.api import load_design
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.design import SCHEMA
from insdesign.design.imu_keys import GRADE_NAMES, grade_source
from insdesign.models.imu.spec import ImuSpec

GOOD = """
[mission]
name = "test"
latitude = "45 deg"
duration = "1 h"
profile = "stationary"
[imu]
grade = "navigation-rlg"
gyro.bias = ["0.01 deg/h", "0.02 deg/h", "0 deg/h"]
[rotation]
law = "sinusoidal"
amplitude = "137.79 deg"
period = "60 s"
[turntable]
inertia = "0.05 kg*m^2"
max_torque = "0.4 N*m"
max_rate = "20 deg/s"
angle_range = "unlimited"
"""


def write(tmp_path, text, name="d.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_default_design_is_the_papers_case():
    d = load_design()
    assert d.rotation.law == "sinusoidal"
    assert math.degrees(d.rotation.amplitude) == pytest.approx(137.79)
    assert d.mission.duration == pytest.approx(3 * 3600)
    assert math.degrees(d.mission.latitude) == pytest.approx(55)
    assert d.imu.grade == "medium-accuracy"
    assert d.mission.profile == "flight" and len(d.mission.segments) > 3
    assert np.all(np.isfinite(d.turntable.max_torque))


def test_good_file_in_SI(tmp_path):
    d = load_design(write(tmp_path, GOOD))
    np.testing.assert_allclose(np.degrees(d.imu.gyro.bias) * 3600, [0.01, 0.02, 0.0])
    # the grade fills in what the file does not give
    nav = load_design(None, ['imu.grade="navigation-rlg"'])
    np.testing.assert_allclose(d.imu.accel.bias, nav.imu.accel.bias)
    assert d.turntable.angle_range[0] == math.inf
    assert d.turntable.inertia.shape == (2,)


def test_normalised_design_loads_back_identically(tmp_path):
    d = load_design()
    d2 = load_design(write(tmp_path, d.to_toml()))
    assert d2.digest() == d.digest()
    for k in SCHEMA:
        a, b = d.values[k], d2.values[k]
        if isinstance(a, np.ndarray):
            np.testing.assert_allclose(a, b, rtol=1e-5)


def test_overrides():
    d = load_design(None, ['rotation.amplitude=140 deg', 'analysis.seed=7',
                           'imu.gyro.bias=["1 deg/h", "2 deg/h", "3 deg/h"]'])
    assert math.degrees(d.rotation.amplitude) == pytest.approx(140)
    assert d.analysis.seed == 7
    assert d.imu.gyro.bias[2] == pytest.approx(math.radians(3) / 3600)
    d3 = d.with_overrides(["rotation.amplitude=100 deg"])
    assert math.degrees(d3.rotation.amplitude) == pytest.approx(100)
    assert d3.analysis.seed == 7


def test_grades_have_sources():
    assert {"navigation-rlg", "medium-accuracy", "tactical"} <= set(GRADE_NAMES)
    biases = [ImuSpec.from_grade(g).gyro.bias[0] for g in
              ("navigation-rlg", "medium-accuracy", "tactical")]
    assert biases == sorted(biases)
    # the paper's medium-accuracy gyros are in the 0.01-0.1 deg/h band
    assert 0.01 <= math.degrees(biases[1]) * 3600 <= 0.1
    for g in GRADE_NAMES:
        assert len(grade_source(g)) > 20


@pytest.mark.parametrize("grade", GRADE_NAMES)
def test_grade_spec_equals_the_default_design_with_that_grade(grade):
    """ImuSpec.from_grade reads the grade itself; through a design it must agree."""
    a = ImuSpec.from_grade(grade)
    b = ImuSpec.from_design(load_design(None, [f'imu.grade="{grade}"']))
    assert a.grade == b.grade == grade and a.rate == b.rate == 100.0
    for part in ("gyro", "accel", "angle_sensor"):
        pa, pb = getattr(a, part), getattr(b, part)
        for name in pa.__dataclass_fields__:
            np.testing.assert_array_equal(getattr(pa, name), getattr(pb, name))


def test_unknown_grade_is_an_argument_error():
    with pytest.raises(ArgumentError, match=r"^unknown IMU grade 'tactcal'; the grades are "
                                            r"navigation-rlg, medium-accuracy, tactical\. "
                                            r"Did you mean 'tactical'\?$"):
        ImuSpec.from_grade("tactcal")
    with pytest.raises(ArgumentError, match="unknown IMU grade"):
        grade_source("none")


def test_byte_order_mark_is_accepted(tmp_path):
    """A UTF-8 byte-order mark (as some Windows editors write) is not part of the TOML."""
    plain = load_design(write(tmp_path, GOOD))
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + GOOD.encode())
    d = load_design(p)
    assert d.digest() == plain.digest() and d.name == "test"
    p.write_bytes(b"\xef\xbb\xbf")                 # only a mark: an empty file
    with pytest.raises(DesignError, match="is empty"):
        load_design(p)
    p.write_bytes(b"\xef\xbb\xbf[rotation]\nlaw = 3 3\n")
    with pytest.raises(DesignError, match=r"is not valid TOML: .*line 2"):
        load_design(p)


BAD = [
    ("typo in a key", '[rotation]\namplitud = "10 deg"\n', r"rotation\.amplitud.*Did you mean 'rotation\.amplitude'"),
    ("typo in a section", '[rotaton]\nlaw = "none"\n', r"unknown section \[rotaton\].*Did you mean 'rotation'"),
    ("wrong dimension", '[imu]\ngyro.bias = "0.01 m/h"\n', r"imu\.gyro\.bias.*speed.*angular rate"),
    ("negative inertia", '[turntable]\ninertia = "-0.05 kg*m^2"\n', r"turntable\.inertia.*greater than 0"),
    ("NaN", '[mission]\nlatitude = nan\n', r"mission\.latitude.*(NaN|finite|not a number)"),
    ("NaN in a string", '[turntable]\nmax_torque = "nan N*m"\n', r"turntable\.max_torque.*finite"),
    ("infinite", '[turntable]\nmax_rate = "inf deg/s"\n', r"turntable\.max_rate.*finite"),
    ("empty file", "", r"empty"),
    ("not TOML", "this is { not toml ]", r"not valid TOML"),
    ("unknown choice", '[rotation]\nlaw = "sinusodal"\n', r"rotation\.law.*Did you mean 'sinusoidal'"),
    ("wrong type", '[analysis]\nseed = "seven"\n', r"analysis\.seed.*whole number"),
    ("missing unit", '[mission]\nduration = 3\n', r"mission\.duration.*no unit.*'3 h'"),
    ("out of range", '[mission]\nlatitude = "95 deg"\n', r"mission\.latitude.*out of range"),
    ("per-axis length", '[imu]\ngyro.bias = ["1 deg/h", "2 deg/h"]\n', r"imu\.gyro\.bias.*3 values"),
    ("section not a table", 'rotation = 3\n', r"rotation.*must be a section"),
    ("segment key", '[mission]\nsegments = [{ kind = "turn", duraton = "1 min" }]\n',
     r"segments\[0\]\.duraton.*Did you mean 'duration'"),
    ("segments too long", '[mission]\nduration = "1 h"\nsegments = [{ kind = "straight", duration = "2 h" }]\n',
     r"mission\.segments.*longer than"),
    ("law needs a key", '[rotation]\nlaw = "continuous"\n[turntable]\nangle_range = "unlimited"\n',
     r"rotation\.rate"),
    ("amplitude beyond range", '[rotation]\namplitude = "170 deg"\n[turntable]\nangle_range = "300 deg"\n',
     r"rotation\.amplitude.*angle_range"),
    ("near the pole", '[mission]\nlatitude = "89.5 deg"\n', r"mission\.latitude.*pole"),
    ("unknown unit", '[turntable]\nmax_torque = "0.4 Nm"\n', r"turntable\.max_torque.*unknown unit 'Nm'"),
    ("segment without duration", '[mission]\nsegments = [{ kind = "turn", heading_change = "9 deg" }]\n',
     r"segments\[0\].*no 'duration'"),
    ("misspelt unlimited", '[turntable]\nangle_range = "unlimted"\n', r"angle_range.*unlimited"),
]


@pytest.mark.parametrize("text, match", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_design_files(tmp_path, text, match):
    with pytest.raises(DesignError, match=match):
        load_design(write(tmp_path, text))


def test_bad_overrides_and_paths(tmp_path):
    with pytest.raises(DesignError, match="KEY=VALUE"):
        load_design(None, ["rotation.amplitude"])
    with pytest.raises(DesignError, match="Did you mean 'mission.duration'"):
        load_design(None, ["mission.duraton=2 h"])
    with pytest.raises(DesignError, match="does not exist"):
        load_design(tmp_path / "missing.toml")
    with pytest.raises(DesignError, match="is a folder"):
        load_design(tmp_path)
    with pytest.raises(DesignError, match="is a section"):
        load_design(None, ["rotation=3"])
    with pytest.raises(DesignError, match="no key"):
        load_design(None, ["=3"])
    p = tmp_path / "bin.toml"
    p.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(DesignError):
        load_design(p)


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "insdesign", *args], capture_output=True,
                          text=True, timeout=120)


def test_cli_check_prints_default_and_rejects_bad(tmp_path):
    r = run_cli("check")
    assert r.returncode == 0, r.stderr
    d = load_design()
    head = (f"# design 'paper-default' from <built-in default>, valid\n"
            f"# normalised design (sha256 {d.digest()[:16]}); it loads back as is\n")
    # the sensor noise as comment lines (the Allan floor of the 0.005 deg/h, 1 h
    # Gauss-Markov gyro bias: 0.6174 x 0.005 deg/h at 1.8926 x 3600 s)
    noise = [ln for ln in r.stdout.splitlines() if ln.startswith("# sensor noise, ")]
    assert len(noise) == 2 and "bias instability 0.003087 deg/h at 6813 s" in noise[0]
    assert r.stdout == head + "".join(ln + "\n" for ln in noise) + d.to_toml() + "\n"
    assert 'amplitude = "137.79 deg"' in r.stdout.splitlines()
    bad = write(tmp_path, '[turntable]\ninertia = "-1 kg*m^2"\n')
    r = run_cli("check", str(bad))
    assert r.returncode == 2
    assert "turntable.inertia" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("check", "--set", "rotation.amplitude=140 deg", "--json")
    assert r.returncode == 0
    import json
    data = json.loads(r.stdout)
    assert data["si"]["rotation.amplitude"] == pytest.approx(math.radians(140))
    r = run_cli("--version")
    assert r.returncode == 0 and r.stdout.startswith("insdesign ")


@pytest.mark.parametrize("overrides, key, peak", [
    (["turntable.max_torque=0.001 N*m"], "turntable.max_torque", "peak torque"),
    (["rotation.period=10 s"], "turntable.max_rate", "peak rate"),
    (["rotation.law=reversing", "rotation.rate=6 deg/s", "rotation.sweep=300 deg"],
     "turntable.max_torque", "peak torque infinite"),
], ids=["weak-motor", "too-fast", "ideal-reversal"])
def test_law_the_turntable_cannot_carry(overrides, key, peak):
    from insdesign.core.errors import InfeasibleDesignError
    from insdesign.models.turntable_load import check_feasible
    d = load_design(None, overrides)          # well formed ...
    with pytest.raises(InfeasibleDesignError, match=f"{key}.*{peak}"):
        check_feasible(d)                     # ... but not realisable
    sets = [a for o in overrides for a in ("--set", o)]
    r = run_cli("simulate", "-q", "--strict", *sets)   # --strict: refused before running
    assert r.returncode == 2 and key in r.stderr and "Traceback" not in r.stderr
    r = run_cli("modulation", *sets)                     # a kinematic analysis: a warning
    assert r.returncode == 0 and r.stderr.startswith("insdesign: warning: ")
    assert key in r.stderr and "Traceback" not in r.stderr
    check_feasible(load_design())             # the default design is realisable


def test_route_over_the_pole_is_refused():
    for command in ("check", "covariance"):
        r = run_cli(command, "-q", "--set", "mission.latitude=88 deg",
                    "--set", "mission.heading=0 deg")
        assert r.returncode == 2, r.stderr
        assert "mission.segments" in r.stderr and "passes latitude 89 deg north" in r.stderr
        assert "Traceback" not in r.stderr


# ============================================== keys checked against law, mode, profile

def test_a_key_of_another_law_is_an_error(tmp_path):
    p = write(tmp_path, '[rotation]\nlaw = "continuous"\nrate = "6 deg/s"\n'
                        'amplitude = "140 deg"\n[turntable]\nangle_range = "unlimited"\n')
    with pytest.raises(DesignError) as err:
        load_design(p)
    assert str(err.value) == (
        "rotation.amplitude: the continuous law does not read rotation.amplitude (reads "
        "rotation.axis, rotation.rate): it would be ignored; remove it, or set rotation.law "
        "to a law that reads it (\"sinusoidal\")")
    # an override of a key the file's law does not read: the same error
    with pytest.raises(DesignError, match=r"^rotation\.rate: the sinusoidal law does not "
                                          r"read rotation\.rate"):
        load_design(None, ["rotation.rate=6 deg/s"])


def test_perfect_alignment_with_alignment_keys_is_an_error(tmp_path):
    p = write(tmp_path, '[alignment]\nmode = "perfect"\nduration = "10 min"\n')
    with pytest.raises(DesignError) as err:
        load_design(p)
    assert str(err.value) == (
        "alignment.duration: alignment.mode = \"perfect\" does not read alignment.duration "
        "(reads no other alignment key): it would be ignored; remove it, or set "
        "alignment.mode to a mode that reads it (\"gyrocompass\")")
    with pytest.raises(DesignError, match=r"alignment\.tilt: alignment\.mode = "
                                          r"\"gyrocompass\" does not read"):
        load_design(None, ["alignment.tilt=1 arcmin"])


def test_an_override_of_the_law_or_mode_drops_the_files_keys_it_does_not_read():
    """--set alignment.mode=perfect on the default file (which gives a duration) and
    --set rotation.law=continuous (the file gives an amplitude) replace the file's mode
    and law; the normalised design shows only what is read, and loads back the same."""
    d = load_design(None, ["alignment.mode=perfect", "rotation.law=continuous",
                           "rotation.rate=6 deg/s", "turntable.angle_range=unlimited"])
    norm = d.normalized()
    assert norm["alignment"] == {"mode": "perfect"}
    assert set(norm["rotation"]) == {"law", "heading_isolation", "axis", "rate"}
    assert "rotation.amplitude" not in d.explicit
    # the ignored keys hold their defaults, so equal normalised designs are equal designs
    assert d.rotation.amplitude == load_design(None, []).rotation.amplitude
    # overrides apply in order: a key set before the law changes is dropped, after it
    # (the user's last word) it is an error
    unlimited = ["turntable.angle_range=unlimited", "rotation.rate=6 deg/s"]
    load_design(None, [*unlimited, "rotation.amplitude=100 deg", "rotation.law=continuous"])
    with pytest.raises(DesignError, match=r"^rotation\.amplitude: the continuous law"):
        load_design(None, [*unlimited, "rotation.law=continuous", "rotation.amplitude=1 deg"])


@pytest.mark.parametrize("name", ["default", "ship", "heavy-block"])
def test_every_example_prints_only_what_it_reads_and_loads_back(tmp_path, name):
    from insdesign.design.scope import reads
    d = load_design(name)
    d2 = load_design(write(tmp_path, d.to_toml()))
    assert d2.digest() == d.digest()
    flat = {f"{s}.{k}" for s, body in d.normalized().items() for k in body}
    assert all(reads(k, d.values) for k in flat if k in SCHEMA)


def test_a_stationary_profile_refuses_flight_keys_but_not_none(tmp_path):
    p = write(tmp_path, '[mission]\nprofile = "stationary"\nspeed = "200 m/s"\n')
    with pytest.raises(DesignError, match=r"^mission\.speed: mission\.profile = "
                                          r"\"stationary\" does not read mission\.speed"):
        load_design(p)
    # 'no segments' and 'at rest' say what a stationary profile is anyway
    d = load_design(write(tmp_path, '[mission]\nprofile = "stationary"\nspeed = "0 m/s"\n'
                                    'segments = []\n'))
    assert d.mission.profile == "stationary"


@pytest.mark.parametrize("seg, match", [
    ('{ kind = "turn", duration = "60 s", heading_change = "0 deg" }',
     r"mission\.segments\[0\]\.heading_change: a 'turn' of 0 deg changes nothing"),
    ('{ kind = "climb", duration = "60 s", altitude_change = "0 m" }',
     r"mission\.segments\[0\]\.altitude_change: a 'climb' of 0 m changes nothing"),
    ('{ kind = "straight", duration = "60 s", heading_change = "10 deg" }',
     r"mission\.segments\[0\]\.heading_change: a 'straight' segment takes no change.*"
     r"make the segment a 'turn'"),
    ('{ kind = "turn", duration = "60 s", heading_change = "10 deg", speed_change = '
     '"1 m/s" }', r"segments\[0\]\.speed_change: a 'turn' segment takes only "
                  r"heading_change"),
], ids=["zero-turn", "zero-climb", "straight-with-turn", "turn-with-speed"])
def test_segment_keys_checked_against_their_kind(tmp_path, seg, match):
    with pytest.raises(DesignError, match=match):
        load_design(write(tmp_path, f'[mission]\nsegments = [{seg}]\n'))


def test_a_swing_beyond_the_cable_is_an_error_not_a_warning():
    with pytest.raises(DesignError, match=r"^rotation\.amplitude: the sinusoidal law swings "
                                          r"-170\.\.170 deg .* turntable\.angle_range = 300"):
        load_design(None, ["rotation.amplitude=170 deg", "turntable.angle_range=300 deg"])


def test_a_turn_too_short_for_its_bank_says_which_duration_passes():
    """90 deg at 220 m/s within 75 deg of bank: the plateau rate g tan(75 deg) / v over
    T - T/4 (a ramp of T/4 below 40 s) gives T >= (pi/2) v / (g tan 75) / 0.75 = 12.59 s."""
    t_min = (math.pi / 2) * 220 / (9.80665 * math.tan(math.radians(75))) / 0.75
    assert t_min == pytest.approx(12.59, abs=0.01)
    from insdesign.models.trajectory import build_trajectory

    def fly(duration):
        return build_trajectory(load_design(None, [f"mission.segments[1].duration={duration}"]))
    with pytest.raises(DesignError, match=r"lengthen the turn to at least 12\.6 s"):
        fly("5 s")
    fly("12.6 s")                                                   # it passes
    with pytest.raises(DesignError, match="bank of 75"):
        fly("12.58 s")


# ============================================== overrides: a string, a mapping, an index

def test_overrides_accept_a_string_a_mapping_and_a_list():
    one = load_design(None, "rotation.amplitude=140 deg")
    assert math.degrees(one.rotation.amplitude) == pytest.approx(140)
    assert one.overrides == ["rotation.amplitude=140 deg"]
    mapping = load_design(None, {"rotation.amplitude": "140 deg",
                                 "imu.gyro.bias": ["1 deg/h", "2 deg/h", "3 deg/h"],
                                 "analysis.seed": 7})
    assert mapping.rotation.amplitude == one.rotation.amplitude
    assert mapping.analysis.seed == 7
    assert mapping.imu.gyro.bias[2] == pytest.approx(math.radians(3) / 3600)
    assert one.with_overrides("analysis.seed=3").analysis.seed == 3
    assert one.with_overrides({"analysis.seed": 4}).analysis.seed == 4
    with pytest.raises(DesignError, match="overrides must be a 'KEY=VALUE' string, a "
                                          "mapping"):
        load_design(None, 3)


def test_an_indexed_override_sets_one_row_of_a_list_of_tables():
    d = load_design(None, ["mission.segments[1].duration=45 s"])
    base = load_design()
    assert d.mission.segments[1]["duration"] == 45.0
    assert d.mission.segments[1]["heading_change"] == base.mission.segments[1]["heading_change"]
    assert [s["duration"] for i, s in enumerate(d.mission.segments) if i != 1] == \
        [s["duration"] for i, s in enumerate(base.mission.segments) if i != 1]
    assert load_design(None, ["mission.segments[-1].duration=50 s"]) \
        .mission.segments[-1]["duration"] == 50.0
    # the same through with_overrides and a mapping
    assert base.with_overrides({"mission.segments[1].duration": "45 s"}).digest() == \
        d.digest()
    with pytest.raises(DesignError, match=r"^mission\.segments\[12\]\.duration: there is "
                                          r"no row 12: mission\.segments has 9 rows"):
        load_design(None, ["mission.segments[12].duration=5 s"])
    with pytest.raises(DesignError, match=r"unknown key 'duraton'.*Did you mean "
                                          r"'duration'"):
        load_design(None, ["mission.segments[1].duraton=5 s"])
    with pytest.raises(DesignError, match=r"rotation\.amplitude is not a list of tables"):
        load_design(None, ["rotation.amplitude[0].x=5 s"])
    r = run_cli("check", "--set", "mission.segments[1].duration=45 s")
    assert r.returncode == 0 and '{ kind = "turn", duration = "45 s", heading_change = ' \
        '"90 deg" },' in r.stdout
