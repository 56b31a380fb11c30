"""HTML tables of results for Jupyter (``_repr_html_``), and a short ``repr`` that never
raises.

Every :class:`~insdesign.core.tables.Tabular` result renders its table here: a header row
``name [unit]`` in the unit a person reads (:func:`~insdesign.core.figures.
display_unit`: nmi or m, deg or arcsec, deg/h or deg/s), the values converted to it, and
for a long table its first and last rows with the count in between (as pandas shows a
frame). A one-row result (an optimum) is shown as a column of ``quantity | value | unit``.
"""

from __future__ import annotations

import html
import math
from typing import Any, Mapping

import numpy as np

__all__ = ["table_html", "mapping_repr", "short"]

#: Rows shown at each end of a long table.
EDGE_ROWS = 5


def _display(v: np.ndarray, unit: str) -> tuple[np.ndarray, str]:
    """``v`` [SI ``unit``] in the unit a person reads, and that unit."""
    from insdesign.core.figures import display_unit, time_unit
    from insdesign.core.units import to_unit
    if v.dtype.kind not in "fiu" or not unit or unit == "1":
        return v, unit
    shown = time_unit(v) if unit == "s" else display_unit(v, unit)
    if shown == unit:
        return v, unit
    try:
        return np.asarray(to_unit(v.astype(float), shown)), shown
    except Exception:   # a unit the parser does not know: SI as is
        return v, unit


def _cell(x: Any) -> str:
    if isinstance(x, (float, np.floating)):
        x = float(x)
        if math.isnan(x):
            return "-"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return f"{x:.5g}"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    return html.escape(str(x))


def table_html(columns: Mapping[str, np.ndarray], units: Mapping[str, str],
               title: str = "", index: str | None = None) -> str:
    """An HTML table of ``columns`` (SI) with each header ``name [unit]`` in display units.

    Parameters
    ----------
    columns : mapping of str to 1-D array
        The columns, one length, SI values.
    units : mapping of str to str
        Each column's SI unit (``""`` or ``"1"``: a ratio or text).
    title : str
        The caption (the result's class and summary).
    index : str, optional
        The column that indexes the rows (shown first, in bold).

    Returns
    -------
    str
    """
    names = list(columns)
    if index in names:
        names.remove(index)
        names.insert(0, index)
    shown = {}
    for k in names:
        shown[k] = _display(np.atleast_1d(np.asarray(columns[k])), units.get(k, ""))
    n = len(next(iter(shown.values()))[0]) if shown else 0
    cap = f"<caption style='text-align:left'>{html.escape(title)}</caption>" if title else ""

    def head(k):
        u = shown[k][1]
        return html.escape(f"{k} [{u}]" if u and u != "1" else k)

    if n == 1 and len(names) > 6:               # one row: a column of quantities
        body = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
                       f"<td>{_cell(shown[k][0][0])}</td>"
                       f"<td>{html.escape(shown[k][1] if shown[k][1] != '1' else '')}</td>"
                       f"</tr>" for k in names)
        return (f"<table>{cap}<thead><tr><th>quantity</th><th>value</th><th>unit</th>"
                f"</tr></thead><tbody>{body}</tbody></table>")
    rows = list(range(n)) if n <= 2 * EDGE_ROWS + 1 else \
        [*range(EDGE_ROWS), None, *range(n - EDGE_ROWS, n)]
    out = [f"<table>{cap}<thead><tr>", *(f"<th>{head(k)}</th>" for k in names),
           "</tr></thead><tbody>"]
    for i in rows:
        if i is None:
            out.append(f"<tr><td colspan='{len(names)}' style='text-align:center'>... "
                       f"{n - 2 * EDGE_ROWS} more rows ...</td></tr>")
            continue
        cells = [f"<{'th' if k == index else 'td'}>{_cell(shown[k][0][i])}"
                 f"</{'th' if k == index else 'td'}>" for k in names]
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append(f"</tbody></table><p>{n} rows x {len(names)} columns</p>")
    return "".join(out)


def short(v: Any, width: int = 90) -> str:
    """A one-line summary of a value for a ``repr`` (arrays by shape, long text cut)."""
    if isinstance(v, np.ndarray):
        text = (np.array2string(v, precision=5, threshold=6, max_line_width=10 ** 6)
                if v.size <= 6 else f"array of shape {v.shape}")
    elif isinstance(v, Mapping):
        text = "{" + ", ".join(f"{k!s}: {short(x, 30)}" for k, x in v.items()) + "}"
    elif isinstance(v, (list, tuple)) and len(v) > 6:
        text = f"{type(v).__name__} of {len(v)}"
    else:
        try:
            text = repr(v)
        except Exception as exc:          # a repr that raises: say so, never raise
            text = f"<{type(v).__name__}: repr failed: {exc}>"
    text = " ".join(text.split())
    return text if len(text) <= width else text[:width - 3] + "..."


def mapping_repr(obj: Mapping, title: str) -> str:
    """The ``repr`` of a dict-like result (an ``OptimizeResult``): a title line, then one
    ``key: value`` line per field, each value summarised by :func:`short`. Unlike
    scipy's formatter it does not fail on an empty nested mapping."""
    keys = [str(k) for k in obj.keys()]
    if not keys:
        return f"{title}()"
    width = max(map(len, keys))
    return "\n".join([title] + [f"  {k.rjust(width)}: {short(obj[k])}" for k in obj.keys()])
