"""What every result object can do: a table with units, and an export to CSV or Parquet.

A result class (a dataclass of arrays, or a :class:`scipy.optimize.OptimizeResult`)
derives from :class:`Tabular` and implements :meth:`Tabular._columns`, returning the
columns of its natural table (for a time history: one row per output time) with the SI
unit of each. It then has:

* :meth:`~Tabular.to_pandas`: a :class:`pandas.DataFrame` whose ``attrs["units"]`` maps
  each column to its unit (pandas is the optional extra ``insdesign[pandas]``);
* :meth:`~Tabular.export`: the same table to ``.csv`` (a header ``name [unit]`` per
  column, no extra dependency) or ``.parquet`` (needs pyarrow), written atomically;
* :func:`read_table`: reads such a file back to ``(columns, units)``;
* ``_repr_html_``: the table in a Jupyter notebook, each header ``name [unit]`` in the
  unit a person reads (:func:`insdesign.core.html.table_html`).

A time history derives from :class:`TimeSeries` instead: its first column is the time
``t`` [s], which indexes the rows of :meth:`~Tabular.to_pandas`, and it also has
:meth:`TimeSeries.to_timeresponse` (a :class:`control.TimeResponseData` whose outputs are
the other columns, so python-control's tools and ``.to_pandas()`` work on it).

Values are SI, as everywhere inside insdesign; display units belong to the plots
(:mod:`insdesign.core.figures`, which every result's ``.plot()`` uses) and the
reports. A new result class gets all of this by deriving from :class:`Tabular` (or
:class:`TimeSeries`), implementing ``_columns`` and, for ``.plot()``, describing its
panels to :func:`insdesign.core.figures.plot_panels`.
"""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from insdesign.core.errors import ArgumentError
from insdesign.core.files import atomic_path

__all__ = ["Tabular", "TimeSeries", "read_table"]

_HEADER = re.compile(r"^(?P<name>.*?)\s*\[(?P<unit>[^\]]*)\]\s*$")


class Tabular:
    """Mixin: a result that is a table of columns with units."""

    #: The column that indexes the rows of :meth:`to_pandas` (a time, a swept value), or
    #: None for a plain range index. It stays a column in :meth:`export`.
    _index = None

    def _columns(self) -> tuple[dict[str, NDArray], dict[str, str]]:
        """Columns (name -> 1-D array, all of one length) and units (name -> SI unit)."""
        raise NotImplementedError

    def _checked_columns(self) -> tuple[dict[str, NDArray], dict[str, str]]:
        cols, units = self._columns()
        n = {len(np.atleast_1d(v)) for v in cols.values()}
        if len(n) > 1:  # pragma: no cover - a programming error in a result class
            raise AssertionError(f"{type(self).__name__} columns differ in length: {n}")
        return {k: np.atleast_1d(np.asarray(v)) for k, v in cols.items()}, \
            {k: units.get(k, "") for k in cols}

    def _html_title(self) -> str:
        """The caption of :meth:`_repr_html_`: the class name (a subclass may add a
        summary)."""
        return type(self).__name__

    def _repr_html_(self) -> str:
        """The table as HTML for Jupyter, headers with display units (nmi, deg, deg/h)."""
        from insdesign.core.html import table_html
        cols, units = self._checked_columns()
        return table_html(cols, units, self._html_title(), self._index)

    def to_pandas(self):
        """The result as a :class:`pandas.DataFrame` (SI values).

        ``df.attrs["units"]`` maps each column to its unit.

        Raises
        ------
        OptionalDependencyError
            Without pandas (``pip install "insdesign[pandas]"``).
        """
        from insdesign.core.optional import require
        pd = require("pandas", f"{type(self).__name__}.to_pandas()")
        cols, units = self._checked_columns()
        df = pd.DataFrame(cols)
        if self._index is not None:
            df = df.set_index(self._index)
        df.attrs["units"] = units
        return df

    def export(self, path: str | Path) -> Path:
        """Write the table to ``path``: ``.csv`` or ``.parquet``, whole or not at all.

        Returns
        -------
        pathlib.Path
            The path written.
        """
        path = Path(path)
        suffix = path.suffix.lower()
        cols, units = self._checked_columns()
        if suffix == ".csv":
            buf = io.StringIO()
            w = csv.writer(buf, lineterminator="\n")
            w.writerow([f"{k} [{units[k]}]" for k in cols])
            rows = zip(*(_cells(v) for v in cols.values()))
            w.writerows(rows)
            with atomic_path(path) as tmp:
                tmp.write_text(buf.getvalue(), encoding="utf-8")
        elif suffix == ".parquet":
            from insdesign.core.optional import require
            require("pyarrow", "Parquet export")
            df = self.to_pandas()
            if self._index is not None:
                df = df.reset_index()
            with atomic_path(path) as tmp:
                df.to_parquet(tmp, index=False)
        else:
            raise ArgumentError(f"cannot export to {path.name!r}: the file name must end in "
                                f".csv or .parquet")
        return path


class TimeSeries(Tabular):
    """Mixin: a :class:`Tabular` time history, whose first column is the time ``t`` [s]."""

    _index = "t"

    #: ``sysname`` of :meth:`to_timeresponse`.
    _sysname = "insdesign"

    def to_timeresponse(self):
        """The columns as a :class:`control.TimeResponseData`: time ``t`` [s], outputs
        the other numeric columns (SI), labelled by their names.

        Returns
        -------
        control.TimeResponseData
        """
        import control as ct
        cols, _ = self._checked_columns()
        names = [k for k, v in cols.items() if k != "t" and v.dtype.kind in "fiu"]
        return ct.TimeResponseData(cols["t"], np.array([cols[k] for k in names]),
                                   output_labels=names, issiso=False,
                                   sysname=self._sysname)


def _cells(v: NDArray) -> list[Any]:
    if v.dtype.kind in "fc":
        return [repr(float(x)) for x in v]
    return [str(x) for x in v.tolist()]


def read_table(path: str | Path) -> tuple[dict[str, NDArray], dict[str, str]]:
    """Read a table written by :meth:`Tabular.export`.

    Returns
    -------
    columns : dict
        Name -> array (float where every cell is a number).
    units : dict
        Name -> unit.
    """
    path = Path(path)
    if path.suffix.lower() == ".parquet":
        from insdesign.core.optional import require
        pd = require("pandas", "reading a Parquet table")
        df = pd.read_parquet(path)
        units = dict(df.attrs.get("units", {}))
        return {k: df[k].to_numpy() for k in df.columns}, {k: units.get(k, "") for k in df}
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ArgumentError(f"{str(path)!r} is empty, not a table written by insdesign")
    names, units = [], {}
    for h in rows[0]:
        m = _HEADER.match(h)
        name, unit = (m["name"], m["unit"]) if m else (h, "")
        names.append(name)
        units[name] = unit
    cols = {}
    for j, name in enumerate(names):
        cells = [r[j] for r in rows[1:]]
        try:
            cols[name] = np.array([float(c) for c in cells])
        except ValueError:
            cols[name] = np.array(cells)
    return cols, units
