"""Column tables ({"columns": [...], "rows": [[...]]}) as a pandas DataFrame, a dict of numpy
arrays, or a dict of lists: the richest that is installed, unless the caller asks.

``kind`` is "auto" (pandas, else numpy, else lists), "pandas", "numpy" or "lists".
"""

try:  # optional
    import numpy as _np
except ImportError:  # pragma: no cover - depends on the machine
    _np = None
try:  # optional
    import pandas as _pd
except ImportError:  # pragma: no cover - depends on the machine
    _pd = None

KINDS = ("auto", "pandas", "numpy", "lists")


def have_pandas():
    return _pd is not None


def have_numpy():
    return _np is not None


def _resolve(kind):
    if kind not in KINDS:
        raise ValueError("kind must be one of %s (got %r)" % (", ".join(KINDS), kind))
    if kind == "auto":
        return "pandas" if _pd is not None else "numpy" if _np is not None else "lists"
    if kind == "pandas" and _pd is None:
        raise ImportError("kind='pandas' needs pandas (Debian: python3-pandas)")
    if kind == "numpy" and _np is None:
        raise ImportError("kind='numpy' needs numpy (Debian: python3-numpy)")
    return kind


def _numeric(values):
    return all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))
               for v in values)


def to_table(doc, kind="auto"):
    """A {"columns", "rows"} document as the requested table kind. Null cells become NaN in
    numeric numpy/pandas columns and stay None in lists."""
    kind = _resolve(kind)
    names = list(doc.get("columns", []))
    rows = doc.get("rows", [])
    cols = {n: [r[i] for r in rows] for i, n in enumerate(names)}
    if kind == "lists":
        return cols
    if kind == "pandas":
        return _pd.DataFrame({n: _pd.Series(v, dtype=float if _numeric(v) and None in v else None)
                              for n, v in cols.items()}, columns=names)
    out = {}
    for n, v in cols.items():
        if _numeric(v) and None in v:
            out[n] = _np.array([_np.nan if x is None else x for x in v], dtype=float)
        elif _numeric(v):
            out[n] = _np.array(v)
        else:
            out[n] = _np.array(v, dtype=object)
    return out
