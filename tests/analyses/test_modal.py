"""Tests of the modal analysis: periods from the poles against closed forms, the table,
and the gyro-bias-to-position frequency response."""

import math

import numpy as np
import pytest

from insdesign.analyses import modal
from insdesign.core import earth
from insdesign.core.errors import ArgumentError
from insdesign.models.error_model import error_model


@pytest.mark.parametrize("lat_deg", [20.0, 55.0, -75.0], ids=["20N", "55N", "75S"])
def test_schuler_foucault_earth_rate_periods_from_poles(lat_deg):
    lat = math.radians(lat_deg)
    r = modal.modal_analysis(lat)
    schuler = float(earth.schuler_period(lat))
    foucault = float(earth.foucault_period(lat))
    assert abs(r.schuler_period / schuler - 1) < 1e-3
    assert abs(r.foucault_period / foucault - 1) < 1e-3
    assert abs(r.earth_rate_period / (2 * math.pi / earth.RATE) - 1) < 1e-3
    # 84.4 min at mid latitudes
    assert 84.0 < r.schuler_period / 60 < 84.8


def test_geometric_mean_is_needed_for_schuler():
    """The arithmetic mean of the split pair is off by W^2 sin^2 / (2 w_s^2) (~0.1% at 55)."""
    lat = math.radians(55.0)
    r = modal.modal_analysis(lat)
    w = sorted(m.frequency for m in r.modes if m.label.startswith("Schuler"))
    ws = 2 * math.pi / float(earth.schuler_period(lat))
    arith = 0.5 * (w[0] + w[1])
    pred = math.sqrt(ws ** 2 + (earth.RATE * math.sin(lat)) ** 2)
    assert abs(arith / pred - 1) < 1e-4   # (the ellipsoid adds ~2e-5)
    assert arith / ws - 1 > 5e-4


def test_modes_and_table_at_speed():
    r = modal.modal_analysis(math.radians(55.0), speed=220.0, heading=math.radians(90.0))
    labels = [m.label for m in r.modes]
    for lab in ("Earth rate", "Schuler + Foucault", "Schuler - Foucault",
                "longitude (neutral)", "vertical channel"):
        assert lab in labels
    txt = modal.modal_table(r)
    assert "Schuler period" in txt and "min" in txt and "h" in txt
    # flying east along a parallel the frozen model is steady: no growing mode
    assert all(m.pole.real < 1e-9 for m in r.modes)


def test_frequency_response_matches_direct_evaluation():
    lat = math.radians(55.0)
    fr = modal.gyro_bias_frequency_response(lat, omega=np.logspace(-5, -1, 30),
                                            modulation_period=120.0)
    sys = error_model(lat)
    i_in = sys.input_labels.index("bgx")
    outs = [sys.output_labels.index(o) for o in ("dE", "dN")]
    H = np.asarray(fr.response.complex).reshape(2, -1)
    for k, w in enumerate(fr.omega):
        direct = sys.C @ np.linalg.solve(1j * w * np.eye(sys.nstates) - sys.A, sys.B[:, i_in])
        np.testing.assert_allclose(H[:, k], direct[outs], rtol=1e-8)
    ws = 2 * math.pi / float(earth.schuler_period(lat))
    assert abs(fr.schuler_frequency / ws - 1) < 1e-12
    assert abs(fr.modulation_to_schuler - (2 * math.pi / 120.0) / ws) < 1e-12
    # above the Schuler frequency the gain falls as w^-3 (gyro -> tilt -> velocity -> position)
    g = modal.gyro_bias_frequency_response(lat, omega=[10 * ws, 100 * ws])
    mag = np.abs(np.asarray(g.response.complex)).reshape(2, -1)
    assert 700 < mag[1, 0] / mag[1, 1] < 1300


def test_pole_latitude_rejected():
    with pytest.raises(ArgumentError, match="pole"):
        modal.modal_analysis(math.radians(90.0))


def test_frequency_response_plot_marks_both_frequencies():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fr = modal.gyro_bias_frequency_response(math.radians(55.0), modulation_period=120.0)
    ax = modal.plot_frequency_response(fr)
    xs = sorted(float(l.get_xdata()[0]) for l in ax.lines if len(set(l.get_xdata())) == 1)
    assert xs == pytest.approx(sorted([fr.schuler_frequency, fr.modulation_frequency]))
    plt.close(ax.figure)


def test_a_real_horizontal_pole_at_speed_is_not_called_vertical():
    """Flying north-east the longitude mode is no longer neutral but a slow real pole of the
    horizontal model; only the poles that the model without a vertical channel lacks are
    labelled "vertical channel" (the baro loop's damped pair, or the free channel's
    +-sqrt(2 g / R) pair)."""
    lat, speed, hdg = math.radians(55.0), 250.0, 0.3
    horiz = modal.modal_analysis(lat, 1000.0, speed, hdg, vertical="none")
    assert "vertical channel" not in [m.label for m in horiz.modes]
    assert "horizontal (aperiodic)" in [m.label for m in horiz.modes]
    for vc, n_vertical in (("baro-damped", 1), ("free", 2)):
        r = modal.modal_analysis(lat, 1000.0, speed, hdg, vertical=vc)
        vert = [m for m in r.modes if m.label == "vertical channel"]
        assert len(vert) == n_vertical
        for m in vert:        # far from every pole of the horizontal model
            assert min(abs(m.pole - h.pole) for h in horiz.modes) > 1e-4
        assert sorted(m.label for m in r.modes if m.label != "vertical channel") == \
            sorted(m.label for m in horiz.modes)
    free = modal.modal_analysis(lat, 0.0, 0.0, hdg, vertical="free")
    w_v = sorted(abs(m.pole.real) for m in free.modes if m.label == "vertical channel")
    np.testing.assert_allclose(w_v, math.sqrt(2 * 9.81 / 6.37e6), rtol=5e-3)
