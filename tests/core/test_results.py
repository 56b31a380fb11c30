"""The Tabular mixin: to_pandas with units, CSV/Parquet export and read-back."""

import os
from dataclasses import dataclass

import numpy as np
import pytest

from insdesign.core.errors import ArgumentError
from insdesign.core.tables import Tabular, read_table


@dataclass
class _Toy(Tabular):
    t: np.ndarray
    x: np.ndarray

    def _columns(self):
        return {"t": self.t, "x": self.x, "label": np.array(["a", "b", "c"])}, \
            {"t": "s", "x": "m"}


def _toy():
    return _Toy(np.array([0.0, 1.0, 2.0]), np.array([1e-17, 1.0 / 3.0, -2.5e12]))


def test_csv_round_trip_is_exact(tmp_path):
    r = _toy()
    p = r.export(tmp_path / "x.csv")
    cols, units = read_table(p)
    assert units == {"t": "s", "x": "m", "label": ""}
    np.testing.assert_array_equal(cols["x"], r.x)          # repr of floats: exact
    assert list(cols["label"]) == ["a", "b", "c"]
    assert p.read_text().splitlines()[0] == "t [s],x [m],label []"
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".part")]


def test_to_pandas_carries_units():
    pd = pytest.importorskip("pandas")
    df = _toy().to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == ["t", "x", "label"]
    assert df.attrs["units"]["x"] == "m"
    np.testing.assert_array_equal(df["x"].to_numpy(), _toy().x)


def test_parquet_round_trip(tmp_path):
    pytest.importorskip("pyarrow")
    r = _toy()
    cols, units = read_table(r.export(tmp_path / "x.parquet"))
    np.testing.assert_array_equal(cols["x"], r.x)


def test_export_refuses_an_unknown_suffix(tmp_path):
    with pytest.raises(ArgumentError, match=r"\.csv or \.parquet"):
        _toy().export(tmp_path / "x.xlsx")
    assert not list(tmp_path.iterdir())


# ============================================== notebooks: HTML tables and reprs

def test_the_html_table_has_display_units_and_cuts_a_long_table():
    from insdesign.core.html import EDGE_ROWS
    n = 40
    r = _Toy(np.arange(n) * 60.0, np.linspace(0, 5000.0, n))
    r._columns = lambda: ({"t": r.t, "x": r.x}, {"t": "s", "x": "m"})
    page = r._repr_html_()
    # 39 min of time in min, 5000 m (> 1 nmi) in nmi
    assert "<th>t [min]</th>" in page and "<th>x [nmi]</th>" in page
    assert f"... {n - 2 * EDGE_ROWS} more rows ..." in page and f"{n} rows x 2 columns" in page
    assert f"<td>{5000 / 1852:.5g}</td>" in page           # the last row, converted
    assert page.count("<tr>") == 1 + 2 * EDGE_ROWS + 1     # header, edges, the gap


def test_mapping_repr_survives_what_scipys_formatter_does_not():
    from scipy.optimize import OptimizeResult

    from insdesign.core.html import mapping_repr
    res = OptimizeResult(x=np.array([1.0, 2.0]), options={}, message="ok")
    with pytest.raises(ValueError, match="empty sequence"):
        repr(res)                                 # scipy's own formatter (the bug)
    text = mapping_repr(res, "result")
    assert text.splitlines() == ["result", "        x: [1. 2.]", "  options: {}",
                                 "  message: 'ok'"]


def test_parquet_without_pyarrow_names_pip_install_pyarrow(tmp_path, monkeypatch, capsys):
    import sys

    from insdesign.cli import main
    from insdesign.core.errors import OptionalDependencyError
    monkeypatch.setitem(sys.modules, "pyarrow", None)      # import pyarrow fails
    with pytest.raises(OptionalDependencyError, match=r"install it with: pip install "
                                                      r"pyarrow \(or with insdesign's"):
        _toy().export(tmp_path / "x.parquet")
    code = main(["covariance", "-q", "--set", "mission.profile=stationary", "--set",
                 "mission.duration=5 min", "--timeseries", str(tmp_path / "x.parquet")])
    err = capsys.readouterr().err
    assert code == 2 and "missing optional package" in err and "invalid design" not in err
    assert "pip install pyarrow" in err and not (tmp_path / "x.parquet").exists()


# ============================================== pictures: the trade chart, the MC cloud

def _cloud_result(n=4000, seed=3):
    from insdesign.analyses.montecarlo import NonlinearMonteCarloResult
    rng = np.random.default_rng(seed)
    P2 = np.array([[4.0e6, 1.2e6], [1.2e6, 1.0e6]])          # m^2, correlated E-N
    en = rng.multivariate_normal([0.0, 0.0], P2, size=n)
    t = np.array([0.0, 3600.0])
    east = np.stack([np.zeros(n), en[:, 0]], axis=1)
    north = np.stack([np.zeros(n), en[:, 1]], axis=1)
    return NonlinearMonteCarloResult(t, east, north, seed, np.arange(n),
                                     np.stack([np.zeros((2, 2)), P2])), P2, en


def test_the_cloud_ellipses_hold_their_probabilities_of_independent_draws():
    """4000 Gaussian draws of the ellipses' own covariance: 50 % and 95 % of them fall
    inside (binomial sigma 0.8 % and 0.34 %; measured 49.65 % and 95.18 % at this seed,
    and 48.6 % inside the CEP circle);
    the labels carry units, the legend sits outside the axes (off the points)."""
    import matplotlib.pyplot as plt
    from matplotlib.path import Path as MPath
    res, P2, en = _cloud_result()
    fig = res.plot(kind="cloud")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "east position error [nmi]"
    assert ax.get_ylabel() == "north position error [nmi]"
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    for p, tol in ((0.5, 0.025), (0.95, 0.012)):
        ln = lines[f"covariance {round(100 * p)} % ellipse"]
        inside = MPath(np.column_stack(ln.get_data())).contains_points(en / 1852.0)
        assert abs(inside.mean() - p) < tol, (p, inside.mean())
    cep = next(v for k, v in lines.items() if k.startswith("covariance CEP"))
    r = np.hypot(*cep.get_data())
    from insdesign.core.statistics import radius_of_probability
    assert np.allclose(r, radius_of_probability(P2, 0.5) / 1852.0)
    assert abs(np.mean(np.hypot(*en.T) <= r[0] * 1852.0) - 0.5) < 0.025   # 1.8 sigma
    assert len(ax.collections[0].get_offsets()) == 4000           # every run's point
    fig.canvas.draw()
    leg = ax.get_legend().get_window_extent()
    assert leg.x0 >= ax.get_window_extent().x1                    # beside, not over
    plt.close(fig)


def _trade():
    from insdesign.optimization.result import Infeasibility, RotationOptimum
    from insdesign.optimization.trade import TradeRow, TradeTable

    def opt(obj, active, ok=True):
        return RotationOptimum(family="f", objective=obj, success=ok,
                               active_constraints=active,
                               solver_status="Solve_Succeeded" if ok else "Maximum_Iter")
    rows = [TradeRow("reversing", False, "reversing", opt(900.0, ["torque", "period_max"])),
            TradeRow("sinusoidal", False, "sinusoidal", opt(700.0, [])),
            TradeRow("indexing", False, "indexing (4-position)", opt(650.0, ["rate"], False)),
            TradeRow("continuous", False, "continuous",
                     infeasibility=Infeasibility("limit", "continuous", "angle_range")),
            TradeRow("dual", False, "indexing-dual", unavailable="a single-axis table")]
    return TradeTable(rows, "end-window", 0.1, design_law_objective=800.0)


def test_the_trade_chart_ranks_the_families_and_says_what_binds_and_what_failed():
    import matplotlib.pyplot as plt
    fig = _trade().plot()
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_yticklabels()]
    # ranked: the successful optima by objective, the unfinished one, then no optimum
    assert labels == ["sinusoidal", "reversing", "indexing (4-position)", "continuous",
                      "indexing-dual"]
    assert ax.get_xlabel() == "objective: horizontal position sigma, end-window [m]"
    texts = [t.get_text() for t in ax.texts]
    assert "700 m  no limit binds" in texts
    assert "900 m  binds: torque; at bound period_max" in texts
    assert any(t.startswith("650 m  not an optimum (Maximum_Iter)") for t in texts)
    assert "infeasible: the angle_range limit" in texts
    assert "not applicable: a single-axis table" in texts
    widths = sorted(round(p.get_width()) for p in ax.patches)
    assert widths[-3:] == [650, 700, 900]
    assert [ln.get_xdata()[0] for ln in ax.get_lines()] == [800.0]   # the design's law
    fig.canvas.draw()
    leg = fig.legends[0].get_window_extent()
    assert leg.y1 <= ax.get_window_extent().y0            # below the axes, off the bars
    plt.close(fig)
