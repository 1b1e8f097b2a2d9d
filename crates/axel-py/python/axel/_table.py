"""The obstacle table of a detection (``found.obstacles``): one row per obstacle, one numpy
column per field.

``len(table)`` is the number of obstacles; ``table["centroid_x_m"]`` a column (numpy);
``table[i]`` row ``i`` as a dict (negative indices count from the end); ``table[mask]`` /
``table[a:b]`` / ``table[[i, j]]`` the table of those rows; iterating gives the rows;
``table.columns`` the column names, and ``keys()``/``values()``/``items()`` the columns as a
dict's; ``to_numpy()`` a structured array, ``to_pandas()`` a DataFrame (pandas installed).
It pickles with its columns.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["ObstacleTable"]


class ObstacleTable:
    """Rows of obstacles over numpy columns of equal length (see the module's doc)."""

    __slots__ = ("_columns",)

    def __init__(self, columns: dict[str, npt.ArrayLike]) -> None:
        cols = {str(k): np.asarray(v) for k, v in columns.items()}
        lengths = {k: v.shape[0] if v.ndim else -1 for k, v in cols.items()}
        if any(n < 0 for n in lengths.values()) or len(set(lengths.values())) > 1:
            raise ValueError(f"columns must be 1-D arrays of one length, got lengths {lengths}")
        self._columns = cols

    @property
    def columns(self) -> tuple[str, ...]:
        """The column names, in order."""
        return tuple(self._columns)

    def __len__(self) -> int:
        first = next(iter(self._columns.values()), None)
        return 0 if first is None else int(first.shape[0])

    def __getitem__(self, key: Any) -> Any:
        if isinstance(key, str):
            try:
                return self._columns[key]
            except KeyError:
                raise KeyError(
                    f"no column {key!r} in the obstacle table (columns: {', '.join(self.columns)})"
                ) from None
        if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
            n = len(self)
            i = int(key)
            if not -n <= i < n:
                raise IndexError(f"obstacle row {i} out of range for a table of {n} obstacles")
            return {k: v[i].item() for k, v in self._columns.items()}
        return ObstacleTable({k: v[key] for k, v in self._columns.items()})

    def __iter__(self) -> Iterator[dict[str, Any]]:
        for i in range(len(self)):
            yield self[i]

    def __contains__(self, name: object) -> bool:
        return name in self._columns

    def keys(self) -> Any:
        """The column names (as a dict's keys)."""
        return self._columns.keys()

    def values(self) -> Any:
        """The columns (as a dict's values)."""
        return self._columns.values()

    def items(self) -> Any:
        """(name, column) pairs (as a dict's items)."""
        return self._columns.items()

    def to_numpy(self) -> npt.NDArray[Any]:
        """The table as a numpy structured array (one record per obstacle)."""
        out = np.empty(len(self), dtype=[(k, v.dtype) for k, v in self._columns.items()])
        for k, v in self._columns.items():
            out[k] = v
        return out

    def to_pandas(self) -> Any:
        """The table as a pandas DataFrame (needs pandas)."""
        import pandas as pd

        return pd.DataFrame({k: v for k, v in self._columns.items()})

    def __getstate__(self) -> dict[str, npt.NDArray[Any]]:
        return self._columns

    def __setstate__(self, state: dict[str, npt.NDArray[Any]]) -> None:
        self._columns = state

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ObstacleTable):
            return NotImplemented
        return self.columns == other.columns and all(
            np.array_equal(self._columns[k], other._columns[k]) for k in self.columns
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"ObstacleTable({len(self)} obstacles; columns: {', '.join(self.columns)})"
