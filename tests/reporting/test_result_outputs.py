"""What every result gives a user: ``.to_pandas()`` with units, ``.export()`` to CSV and
Parquet that reads back exactly, ``.plot()`` in display units (an Agg figure, closed), and
``control.TimeResponseData`` for the time series."""

import math

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest

import insdesign
from insdesign.analyses.alignment import align
from insdesign.analyses.budget import error_budget
from insdesign.analyses.modulation import analyze
from insdesign.analyses.montecarlo import nonlinear_monte_carlo
from insdesign.analyses.simulation import OUTPUT_NAMES
from insdesign.analyses.sweeps import amplitude_sweep
from insdesign.api import load_design
from insdesign.core.errors import ArgumentError
from insdesign.core.figures import Panel, Series, display_unit, plot_panels, time_unit
from insdesign.core.tables import read_table
from insdesign.models.rotation import law_from_design
from insdesign.optimization import pareto_curve

matplotlib.use("Agg")
DEG = math.pi / 180
SHORT = ["mission.profile=stationary", "mission.segments=[]", "mission.duration=20 min",
         "imu.rate=20 Hz"]


@pytest.fixture(scope="module")
def design():
    return load_design(None, SHORT)


@pytest.fixture(scope="module")
def results(design):
    """One result of each kind, on a short stationary design."""
    opt = insdesign.optimize(design)
    return {
        "simulation": insdesign.simulate(design),
        "covariance": insdesign.covariance(design),
        "sweep": amplitude_sweep(design, [0.0, 90 * DEG, 137.79 * DEG]),
        "optimum": opt,
        "pareto": pareto_curve(design, "max_torque", [0.004, 0.1, 0.4]),
        "modulation": analyze(law_from_design(design)),
        "budget": error_budget(design),
        "alignment": align(design),
        "nonlinear_monte_carlo": nonlinear_monte_carlo(design, runs=3, workers=1),
    }


KINDS = ["simulation", "covariance", "sweep", "optimum", "pareto", "modulation", "budget",
         "alignment", "nonlinear_monte_carlo"]


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


# ------------------------------------------------------------------ tables

@pytest.mark.parametrize("kind", KINDS)
def test_to_pandas_carries_the_units_of_every_column(results, kind):
    df = results[kind].to_pandas()
    units = df.attrs["units"]
    assert set(units) == set(df.columns) | ({df.index.name} - {None})
    numeric = [c for c in df.columns if df[c].dtype.kind == "f"]
    assert numeric and all(units[c] for c in numeric), units


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_export_reads_back_exactly(results, kind, suffix, tmp_path):
    res = results[kind]
    df = res.to_pandas().reset_index() if res._index else res.to_pandas()
    path = res.export(tmp_path / f"{kind}{suffix}")
    cols, units = read_table(path)
    assert list(cols) == list(df.columns)
    assert units == {k: df.attrs["units"].get(k, "") for k in df.columns}
    for k in df.columns:
        if df[k].dtype.kind == "f":
            np.testing.assert_array_equal(cols[k], df[k].to_numpy(), err_msg=k)
        elif df[k].dtype.kind in "iub":
            np.testing.assert_array_equal(np.asarray(cols[k]).astype(df[k].dtype),
                                          df[k].to_numpy(), err_msg=k)
        else:
            assert [str(c) for c in cols[k]] == [str(c) for c in df[k]], k
    assert [p.name for p in tmp_path.iterdir()] == [path.name]    # no temporary left


def test_the_simulation_table_is_its_arrays(results):
    r = results["simulation"]
    df = r.to_pandas()
    assert df.index.name == "t" and list(df.columns) == list(OUTPUT_NAMES)
    np.testing.assert_array_equal(df.index.to_numpy(), r.t)
    np.testing.assert_array_equal(df["dN"].to_numpy(), r.position_error_n[:, 1])
    np.testing.assert_array_equal(df["droll"].to_numpy(), r.roll_error)
    assert (df.attrs["units"]["dVE"], df.attrs["units"]["phiU"]) == ("m/s", "rad")


def test_the_covariance_table_is_its_sigmas(results):
    r = results["covariance"]
    df = r.to_pandas()
    for name, unit in zip(r.state_names, r.state_units):
        np.testing.assert_array_equal(df[f"sigma_{name}"].to_numpy(), r.sigma_of(name))
        assert df.attrs["units"][f"sigma_{name}"] == unit
    np.testing.assert_array_equal(df["cep"].to_numpy(), r.cep)
    np.testing.assert_array_equal(df["sigma_psiU"].to_numpy(), r.body_attitude_sigma[:, 2])


def test_the_optimum_is_one_row_of_its_numbers(results):
    opt = results["optimum"]
    row = opt.to_pandas().iloc[0]
    assert row["amplitude"] == opt.x["amplitude"] and row["period"] == opt.x["period"]
    assert row["objective"] == opt.objective and row["status"] == opt.status
    assert row["peak_torque"] == opt.peaks["torque"]
    units = opt.to_pandas().attrs["units"]
    assert (units["amplitude"], units["period"], units["peak_rate"]) == ("rad", "s", "rad/s")
    assert units["sensitivity_torque"] == "m/(N*m)"


def test_the_pareto_table_is_indexed_by_the_parameter(results):
    c = results["pareto"]
    df = c.to_pandas()
    assert df.index.name == "max_torque" and df.attrs["units"]["max_torque"] == "N*m"
    np.testing.assert_array_equal(df.index.to_numpy(), c.values)
    np.testing.assert_array_equal(df["objective"].to_numpy(), c.objective)


def test_the_modulation_table_is_mean_C_ns_by_sensor_axis(results):
    m = results["modulation"]
    df = m.to_pandas()
    assert list(df.index) == ["x", "y", "z"]
    C = np.where(np.abs(m.mean_C_ns) <= m.abserr["mean_C_ns"], 0.0, m.mean_C_ns)
    np.testing.assert_array_equal(df[["mean_C_ns_E", "mean_C_ns_N", "mean_C_ns_U"]]
                                  .to_numpy(), C.T)
    # the sinusoid about z, body level: mean(cos phi) = J0(phi_m) (13), mean(sin phi) = 0
    from scipy.special import j0
    amp = load_design(None, SHORT).rotation.amplitude
    assert df.loc["x", "mean_C_ns_E"] == pytest.approx(j0(amp), abs=1e-14)
    assert df.loc["y", "mean_C_ns_E"] == 0.0 and df.loc["z", "mean_C_ns_U"] == 1.0


def test_amplitude_sweep_table(results):
    s = results["sweep"]
    df = s.to_pandas()
    np.testing.assert_array_equal(df.index.to_numpy(), s.amplitude)
    np.testing.assert_array_equal(df["ratio"].to_numpy(), s.ratio)
    assert df.attrs["units"]["final_horizontal_error"] == "m"


# ------------------------------------------------------------------ time responses

@pytest.mark.parametrize("kind", ["simulation", "covariance"])
def test_time_series_are_time_responses(results, kind):
    import control as ct
    r = results[kind]
    resp = r.to_timeresponse()
    df = r.to_pandas()
    assert isinstance(resp, ct.TimeResponseData)
    assert list(resp.output_labels) == list(df.columns)
    np.testing.assert_array_equal(resp.time, r.t)
    np.testing.assert_array_equal(resp.outputs[2], df.iloc[:, 2].to_numpy())
    assert list(resp.to_pandas().columns[1:]) == list(df.columns)


# ------------------------------------------------------------------ plots

@pytest.mark.parametrize("kind,panels", [("simulation", 5), ("covariance", 4),
                                         ("sweep", 2), ("optimum", 3), ("pareto", 1),
                                         ("modulation", 2), ("budget", 2),
                                         ("alignment", 1), ("nonlinear_monte_carlo", 1)])
def test_plot_draws_labelled_panels_in_display_units(results, kind, panels):
    fig = results[kind].plot()
    axes = fig.axes
    assert len(axes) == panels
    for ax in axes:
        assert ax.get_ylabel() and ax.get_xlabel()
        assert "[rad" not in ax.get_ylabel() and "[rad" not in ax.get_xlabel()


def test_simulation_plot_shows_metres_and_arcsec_of_the_result(results):
    r = results["simulation"]
    fig = r.plot()
    hor, _, vel, att, _ = fig.axes
    unit = display_unit(r.horizontal_error, "m")
    assert hor.get_ylabel() == f"horizontal position error [{unit}]"
    scale = 1852.0 if unit == "nmi" else 1.0
    np.testing.assert_allclose(hor.lines[0].get_ydata(), r.horizontal_error / scale)
    assert att.get_ylabel().endswith(f"[{display_unit(r.attitude_error_n, 'rad')}]")
    if att.get_ylabel().endswith("[arcsec]"):
        np.testing.assert_allclose(att.lines[0].get_ydata(),
                                   r.attitude_error_n[:, 0] / (DEG / 3600))
    assert vel.get_xlabel() == "time [min]"            # 20 min
    np.testing.assert_allclose(vel.lines[0].get_xdata(), r.t / 60)


def test_optimum_plot_draws_the_limits(results):
    opt = results["optimum"]
    fig = opt.plot()
    rate_ax, torque_ax = fig.axes[1], fig.axes[2]
    assert rate_ax.get_ylabel() == "table rate [deg/s]"
    lim = opt.load.margin("torque").limit
    assert lim in [ln.get_ydata()[0] for ln in torque_ax.lines]


def test_plot_on_given_axes_and_a_wrong_count(results):
    fig, axs = plt.subplots(1, 2)
    assert results["sweep"].plot(axes=axs) is fig
    with pytest.raises(ArgumentError, match="one Axes per panel"):
        results["sweep"].plot(axes=axs[:1])


def test_display_units_follow_the_magnitude():
    assert display_unit([100.0], "m") == "m" and display_unit([1852.0], "m") == "nmi"
    assert display_unit([DEG / 3600], "rad") == "arcsec"
    assert display_unit([DEG / 2], "rad") == "arcmin"
    assert display_unit([2 * DEG], "rad") == "deg"
    assert display_unit([0.01 * DEG / 3600], "rad/s") == "deg/h"
    assert display_unit([10 * DEG], "rad/s") == "deg/s"
    assert display_unit([np.nan, 3.0], "m/s") == "m/s"
    assert (time_unit([0, 600]), time_unit([0, 601]), time_unit([0, 3 * 3600])) == \
        ("s", "min", "h")


def test_plot_panels_converts_each_series():
    t = np.linspace(0, 2 * 3600, 5)
    fig = plot_panels(t, "s", "time", [Panel("x", "m", [Series("a", t * 10.0)])])
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("time [min]", "x [nmi]")
    np.testing.assert_allclose(ax.lines[0].get_xdata(), t / 60)
    np.testing.assert_allclose(ax.lines[0].get_ydata(), t * 10 / 1852)


@pytest.mark.parametrize("kind", KINDS)
def test_without_pandas_to_pandas_names_the_extra_and_csv_still_works(results, kind,
                                                                       tmp_path,
                                                                       monkeypatch):
    """pandas is an optional extra: without it .to_pandas() says how to install it, and
    the CSV export (which does not need it) still writes the table."""
    import sys

    from insdesign.core.errors import OptionalDependencyError
    monkeypatch.setitem(sys.modules, "pandas", None)       # import pandas fails
    with pytest.raises(OptionalDependencyError, match=r'pip install "insdesign\[pandas\]"'):
        results[kind].to_pandas()
    cols, units = read_table(results[kind].export(tmp_path / "t.csv"))
    assert cols and set(units) == set(cols)
