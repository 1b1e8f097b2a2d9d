"""axel.errors: the exception hierarchy of every axel call.

``AxelError`` is the base; one subclass per library crate:

- ``DemError`` (axel-terrain: DEM files, grids, obstacle detection), a ``ValueError``;
- ``PlanError`` (axel-plan: regions, sleeves, plans), a ``ValueError``; an infeasible case
  raises its subclass ``InfeasiblePlan`` with ``details`` (every sleeve's failure);
- ``DynError`` (axel-dyn: rovers, tension, simulation), a ``ValueError``;
- ``HardwareError`` (axel-hw: CAN bus, CANopen, the simulated rover), an ``OSError``; a bad
  argument or text given to it (a parameter out of range, an unknown leg or fault spec)
  raises its subclass ``HardwareValueError``, also a ``ValueError``.

An error reading or writing a file is also the matching ``OSError`` subclass
(``DemFileNotFoundError`` is a ``DemError`` and a ``FileNotFoundError``, with ``errno``,
``filename`` and, as ``strerror``, the whole message). Every instance carries ``kind`` (the Rust variant's name, e.g.
``"NotFormat"``) and the variant's fields as attributes (``path``, ``name``, ``value``,
``reason``, ``obstacle_id``, ...; the common ones read ``None`` where the variant has no
such field). They pickle with all of it (a worker's error reaches a Dask client whole).

Nothing here imports the compiled core; the core raises these classes.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "AxelError",
    "DemError",
    "DemFileNotFoundError",
    "DemPermissionError",
    "DemOSError",
    "PlanError",
    "PlanOSError",
    "InfeasiblePlan",
    "DynError",
    "DynFileNotFoundError",
    "DynOSError",
    "HardwareError",
    "HardwareValueError",
    "TerrainError",
    "DynamicsError",
]


class AxelError(Exception):
    """Base class of every axel error.

    ``kind`` is the Rust error variant's name; the variant's fields are attributes. ``path``
    is the file involved (``None`` when none is).
    """

    kind: str | None = None
    cause_kind: str | None = None
    path: str | None = None
    format: str | None = None
    name: str | None = None
    value: Any = None
    reason: str | None = None
    what: str | None = None
    x: float | None = None
    y: float | None = None
    obstacle_id: int | None = None

    def __reduce__(self) -> tuple[Any, ...]:
        # The fields are set after construction (and OSError's errno, strerror and filename
        # are not in __dict__): a pickle carries them all, so that a Dask worker's error
        # reaches the client whole.
        state = dict(self.__dict__)
        if isinstance(self, OSError):
            # Only those set: one set to None would show in str() ("[Errno None] None: None").
            os_fields = {"errno": self.errno, "strerror": self.strerror, "filename": self.filename}
            state.update({k: v for k, v in os_fields.items() if v is not None})
        return (_rebuild, (type(self), self.args, state))


def _rebuild(cls: type[AxelError], args: tuple[Any, ...], state: dict[str, Any]) -> AxelError:
    """An error from its pickle (``AxelError.__reduce__``)."""
    e = cls(*args)
    for name, value in state.items():
        setattr(e, name, value)
    return e


class DemError(AxelError, ValueError):
    """A DEM, terrain-model or obstacle-detection error (axel-terrain)."""


class DemFileNotFoundError(DemError, FileNotFoundError):
    """A DEM file that does not exist (also a ``FileNotFoundError``)."""


class DemPermissionError(DemError, PermissionError):
    """A DEM file that may not be read or written (also a ``PermissionError``)."""


class DemOSError(DemError, OSError):
    """Any other operating-system error on a DEM file (also an ``OSError``)."""


class PlanError(AxelError, ValueError):
    """A planning-geometry or planner error (axel-plan)."""


class PlanOSError(PlanError, OSError):
    """A plan output (PNG, JSON) that could not be written (also an ``OSError``)."""


class InfeasiblePlan(PlanError):
    """No sleeve admits a feasible round trip; ``details`` holds every sleeve's failure
    (the ``Infeasibility`` of axel-plan as a dict)."""

    details: dict[str, Any] | None = None


class DynError(AxelError, ValueError):
    """A rover-description, tension or simulation error (axel-dyn)."""


class DynFileNotFoundError(DynError, FileNotFoundError):
    """A rover file that does not exist (also a ``FileNotFoundError``)."""


class DynOSError(DynError, OSError):
    """Any other operating-system error on a rover or trajectory file (also an ``OSError``)."""


class HardwareError(AxelError, OSError):
    """A CAN bus, CANopen or simulated-rover error (axel-hw), also an ``OSError``."""


class HardwareValueError(HardwareError, ValueError):
    """A bad argument or text given to axel-hw (``name``, ``value``, ``reason`` or ``what``
    set), also a ``ValueError``."""


# The names of the first releases, kept so existing ``except`` clauses keep working.
TerrainError = DemError
DynamicsError = DynError
