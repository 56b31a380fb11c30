"""Memory follows the outputs, not the mission (issue 21, item 6).

The peak resident set itself is measured by ``benchmarks/bench_memory.py`` (a fresh
process per case), not here: these tests check that the bounded paths give the same
numbers as the whole-array ones, bit for bit.
"""

import numpy as np
import pytest

from insdesign.analyses.simulation import simulate
from insdesign.api import load_design

FIELDS = ("t", "position_error_n", "velocity_error_n", "attitude_error_n",
          "body_attitude_error_n", "heading_error", "pitch_error", "roll_error", "lat",
          "lon", "alt", "alpha")


@pytest.mark.parametrize("case", ["dual-axis-lever", "single-axis"])
def test_comparison_in_blocks_equals_one_block(case, monkeypatch):
    """The comparison with the truth in blocks of 7 outputs gives bit for bit the errors
    of one block over every output (the whole-array evaluation the simulation did before
    it was blocked); a manoeuvring trajectory (the full true state), a dual-axis law (the
    outer angle) and the angle-sensor readings of the spec included."""
    import insdesign.analyses.simulation as sm
    seg = ('mission.segments=[{kind="straight", duration="1 min"}, '
           '{kind="turn", duration="60 s", heading_change="90 deg"}]')
    over = {"dual-axis-lever": ['imu.lever_arm=["0.1 m", "-0.2 m", "0.05 m"]',
                                'rotation.law="indexing"', 'rotation.scheme="16-position"',
                                'turntable.angle_range="unlimited"'],
            "single-axis": []}[case]
    d = load_design().with_overrides(['mission.duration="3 min"', 'imu.rate="50 Hz"',
                                      'analysis.output_step="0.1 s"', seg] + over)
    monkeypatch.setattr(sm, "COMPARE_OUTPUTS", 1 << 30)
    whole = simulate(d)
    monkeypatch.setattr(sm, "COMPARE_OUTPUTS", 7)
    blocked = simulate(d)
    assert whole.t.shape[0] > 10 * 7 + 3            # many blocks and a partial last one
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(blocked, name), getattr(whole, name),
                                      err_msg=name)
    assert whole.final_horizontal_error > 0
    assert np.all(np.abs(whole.body_attitude_error_n) > 0)


def test_last_output_after_a_partial_output_step(monkeypatch):
    """A mission that is not a whole number of output steps ends with its last IMU
    instant as an output, whatever the blocks (the chunk bounds found by search)."""
    import insdesign.analyses.simulation as sm
    d = load_design(None, ['mission.profile="stationary"', 'mission.duration="61.3 s"',
                           'imu.rate="10 Hz"', 'analysis.output_step="2 s"'])
    monkeypatch.setattr(sm, "CHUNK_STEPS", 50)
    monkeypatch.setattr(sm, "COMPARE_OUTPUTS", 4)
    r = simulate(d)
    monkeypatch.setattr(sm, "CHUNK_STEPS", 1 << 30)
    monkeypatch.setattr(sm, "COMPARE_OUTPUTS", 1 << 30)
    w = simulate(d)
    np.testing.assert_array_equal(r.t, np.r_[np.arange(31) * 2.0, 61.3])
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(r, name), getattr(w, name), err_msg=name)


@pytest.mark.parametrize("case", ["flight", "ship"])
def test_position_grid_in_chunks_equals_one_chunk(case, monkeypatch):
    """The trajectory's position nodes and their rates computed in chunks of 1000 nodes
    are bit for bit those of one chunk over the whole grid (the rates of a 10-day ship
    mission took 40 MB of work arrays at once)."""
    from pathlib import Path

    import insdesign
    import insdesign.models.trajectory as tr
    if case == "ship":
        d = load_design(Path(insdesign.__file__).parent / "data" / "ship.toml",
                        ['mission.duration="49 h"'])
    else:
        d = load_design(None, ['mission.duration="3 h"'])
    monkeypatch.setattr(tr, "POSITION_CHUNK", 1 << 30)
    whole = tr.build_trajectory(d)
    monkeypatch.setattr(tr, "POSITION_CHUNK", 1000)
    chunked = tr.build_trajectory(d)
    assert whole._grid.size > 10 * 1000
    for name in ("_grid", "_pos", "_dpos"):
        np.testing.assert_array_equal(getattr(chunked, name), getattr(whole, name),
                                      err_msg=name)
    assert np.ptp(whole._pos[:, 0]) > 0               # the route moves
