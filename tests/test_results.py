"""The Tabular mixin: to_pandas with units, CSV/Parquet export and read-back."""

import os
from dataclasses import dataclass

import numpy as np
import pytest

from insdesign.errors import ArgumentError
from insdesign.results import Tabular, read_table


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
    from insdesign.presentation.html import EDGE_ROWS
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

    from insdesign.presentation.html import mapping_repr
    res = OptimizeResult(x=np.array([1.0, 2.0]), options={}, message="ok")
    with pytest.raises(ValueError, match="empty sequence"):
        repr(res)                                 # scipy's own formatter (the bug)
    text = mapping_repr(res, "result")
    assert text.splitlines() == ["result", "        x: [1. 2.]", "  options: {}",
                                 "  message: 'ok'"]


def test_parquet_without_pyarrow_names_pip_install_pyarrow(tmp_path, monkeypatch, capsys):
    import sys

    from insdesign.cli import main
    from insdesign.errors import OptionalDependencyError
    monkeypatch.setitem(sys.modules, "pyarrow", None)      # import pyarrow fails
    with pytest.raises(OptionalDependencyError, match=r"install it with: pip install "
                                                      r"pyarrow \(or with insdesign's"):
        _toy().export(tmp_path / "x.parquet")
    code = main(["covariance", "-q", "--set", "mission.profile=stationary", "--set",
                 "mission.duration=5 min", "--timeseries", str(tmp_path / "x.parquet")])
    err = capsys.readouterr().err
    assert code == 2 and "missing optional package" in err and "invalid design" not in err
    assert "pip install pyarrow" in err and not (tmp_path / "x.parquet").exists()
