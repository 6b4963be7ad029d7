"""Reading a system argument: the one place that turns a user's plant into matrices.

Every public function of the design and analysis layers (and the augmentation, the mission
compensators) takes a system as a :class:`control.StateSpace`, a :class:`control.TransferFunction`
or a tuple ``(A, B, C[, D])``. :func:`read_system` is the single implementation: it checks the
shapes, the finite entries and the sample time, and keeps the signal names. The historical
entry points are thin views of it:

* :func:`system_data` (design layer): a :class:`SystemData`, a bad period named ``<name>.dt``;
* :func:`sampled_ss_data` (analysis layer): ``(A, B, C, D, dt)``, a bad period named ``<name>``;
* :func:`ss_data`: ``(A, B, C, D)`` of a continuous system.

Sample times follow python-control: ``dt = 0`` or ``None`` is continuous time, ``dt > 0`` a
discrete system of that period; ``dt = True`` (discrete, period unspecified) is refused, since
frequencies in rad/s and every design at a rate need the period.

Reading a system does not import python-control: an object can be one of its systems only once
python-control is loaded, so :func:`is_statespace` / :func:`is_system` look for it in
:data:`sys.modules` (importing it costs about a second, and a study of arrays never needs it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from sys import modules as sys_modules
from typing import TYPE_CHECKING, Any, Literal, overload

import numpy as np

from lqgltr._validate import as_matrix
from lqgltr.errors import InputError, InputTypeError

if TYPE_CHECKING:
    import control

__all__ = [
    "SystemData",
    "check_dt",
    "is_statespace",
    "is_system",
    "read_system",
    "same_dt",
    "sampled_ss_data",
    "ss_data",
    "system_data",
]


@overload
def check_dt(name: str, dt: Any, *, continuous_ok: Literal[False], of: str | None = None) -> float: ...


@overload
def check_dt(name: str, dt: Any, *, continuous_ok: bool = True, of: str | None = None) -> float | None: ...


def check_dt(name: str, dt: Any, *, continuous_ok: bool = True, of: str | None = None) -> float | None:
    """Validate a sampling period (seconds): a finite number > 0.

    The one sample-time check of the package (the analysis layer's systems and the design
    layer's ``dt=`` arguments).

    Parameters
    ----------
    name : str
        Argument named in the error.
    dt : Any
        The value to check.
    continuous_ok : bool
        ``True`` (default): ``None`` and ``0`` mean continuous time and give ``None``.
        ``False``: a period is required and ``None``/``0`` are refused.
    of : str, optional
        What the value is when ``name`` is not the period itself, e.g. ``"sample time"`` for a
        system argument: the message then reads ``"sys: sample time must be ..."``.

    Returns
    -------
    float or None
        The period, or ``None`` for continuous time (``continuous_ok`` only).

    Raises
    ------
    InputError
        ``True``/``False`` (python-control's ``dt=True``, discrete with an unspecified period:
        frequencies in rad/s need the period), a non-number, NaN, inf or ``dt <= 0``.
    """
    what = "" if of is None else f"{of} "
    if continuous_ok and (dt is None or (not isinstance(dt, bool) and isinstance(dt, (int, float)) and dt == 0)):
        return None
    if isinstance(dt, bool):
        raise InputError(name, f"{what}must be a positive number of seconds, got {dt!r} "
                               "(a discrete system needs its numeric sampling period)")
    try:
        val = float(dt)
    except (TypeError, ValueError):
        raise InputError(name, f"{what}must be a positive number of seconds, got {dt!r}") from None
    if not (math.isfinite(val) and val > 0):
        raise InputError(name, f"{what}must be a positive finite number of seconds, got {dt!r}")
    return val


def same_dt(name: str, dt: float | None, ref_name: str, ref_dt: float | None) -> None:
    """Refuse a ``name`` system whose sampling period differs from ``ref_name``'s (continuous is
    ``None`` or 0): plant and compensator of one loop must run at one rate."""
    a = None if dt in (None, 0) else float(dt)
    b = None if ref_dt in (None, 0) else float(ref_dt)
    if a is None and b is None:
        return
    if a is None or b is None or abs(a - b) > 1e-12 * max(a, b):
        def show(v: float | None) -> str:
            return "continuous" if v is None else f"dt={v:g}"

        raise InputError(name, f"sampling period {show(a)} does not match {ref_name}'s ({show(b)})")


def is_statespace(obj: Any) -> bool:
    """``isinstance(obj, control.StateSpace)``, without importing python-control (module docstring)."""
    ctl = sys_modules.get("control")
    return ctl is not None and isinstance(obj, ctl.StateSpace)


def _is_transfer_function(obj: Any) -> bool:
    ctl = sys_modules.get("control")
    return ctl is not None and isinstance(obj, ctl.TransferFunction)


def is_system(obj: Any) -> bool:
    """True for a system argument that is not a bare matrix: a python-control LTI system
    (StateSpace or TransferFunction) or a :class:`SystemData` (the design layer's own plants,
    which keep python-control off the run path)."""
    return isinstance(obj, SystemData) or is_statespace(obj) or _is_transfer_function(obj)


@dataclass(frozen=True, eq=False)
class SystemData:
    """A plant as matrices plus its sample time and signal names.

    Attributes
    ----------
    A, B, C, D : ndarray
    dt : float or None
        Sample time (s) of a discrete system, None for continuous time.
    input_labels, output_labels, state_labels : tuple of str or None
        Signal names of a python-control system; None for a tuple of matrices.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float | None
    input_labels: tuple[str, ...] | None = None
    output_labels: tuple[str, ...] | None = None
    state_labels: tuple[str, ...] | None = None

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(n, m, p)``: states, inputs, outputs."""
        return self.A.shape[0], self.B.shape[1], self.C.shape[0]

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C, D)``."""
        return self.A, self.B, self.C, self.D

    def labels(self) -> dict[str, Any]:
        """Keyword arguments naming the signals of a :func:`control.ss` built on this plant."""
        out: dict[str, Any] = {}
        if self.input_labels is not None:
            out["inputs"] = list(self.input_labels)
        if self.output_labels is not None:
            out["outputs"] = list(self.output_labels)
        if self.state_labels is not None:
            out["states"] = list(self.state_labels)
        return out

    def ss(self) -> control.StateSpace:
        """The plant as a :class:`control.StateSpace` with its sample time and signal names."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, *(() if self.dt is None else (self.dt,)),
                          **self.labels())


def _tuple_data(name: str, sys: tuple[Any, ...] | list[Any]) -> tuple[np.ndarray, ...]:
    A = as_matrix(f"{name}.A", sys[0])
    if A.shape[0] != A.shape[1]:
        raise InputError(f"{name}.A", f"must be square, got {A.shape[0]}x{A.shape[1]}")
    n = A.shape[0]
    B = as_matrix(f"{name}.B", sys[1], (n, None))
    C = as_matrix(f"{name}.C", sys[2], (None, n))
    D = (as_matrix(f"{name}.D", sys[3], (C.shape[0], B.shape[1])) if len(sys) == 4
         else np.zeros((C.shape[0], B.shape[1])))
    return A, B, C, D


def read_system(name: str, sys: Any, *, discrete: bool = True, dt_name: str | None = None) -> SystemData:
    """Read a system argument (the one implementation behind every system-reading helper).

    Parameters
    ----------
    name : str
        Argument name for error messages.
    sys : control.StateSpace, control.TransferFunction, SystemData or tuple
        ``(A, B, C[, D])`` tuples are continuous time; a python-control system or a
        :class:`SystemData` keeps its ``dt`` and its signal names.
    discrete : bool
        Accept discrete systems (default). ``False`` refuses them, naming ``name``.
    dt_name : str, optional
        Argument named when the system's own period is not a positive finite number:
        ``"<name>.dt"`` by default (the design layer); ``name`` itself gives the analysis
        layer's ``"<name>: sample time must be ..."``.

    Raises
    ------
    InputError
        Bad shapes, NaN/inf, a transfer function without a realization, a discrete system where
        it is not supported, ``dt=True`` or a period that is not a positive finite number.
    TypeError
        Not a system.
    """
    if _is_transfer_function(sys):
        import control

        try:
            sys = control.ss(sys)
        except (ValueError, np.linalg.LinAlgError) as exc:
            raise InputError(name, f"cannot realize the transfer function ({exc})") from None
    if is_statespace(sys):
        dt: float | None = None
        if sys.dt not in (0, None):
            if sys.dt is True:
                raise InputError(name, "discrete system with an unspecified sample time (dt=True); give dt > 0")
            if not discrete:
                raise InputError(name, f"must be continuous-time, got a sampled system (dt={sys.dt})")
            where = f"{name}.dt" if dt_name is None else dt_name
            dt = check_dt(where, sys.dt, continuous_ok=False, of="sample time" if where == name else None)
        A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
        n = A.shape[0]
        B = B.reshape(n, -1) if n else B.reshape(0, sys.ninputs)
        C = C.reshape(-1, n) if n else C.reshape(sys.noutputs, 0)
        for label, M in (("A", A), ("B", B), ("C", C), ("D", D)):
            if not np.all(np.isfinite(M)):
                raise InputError(name, f"contains NaN or inf (in its {label} matrix)")
        return SystemData(A, B, C, D, dt, tuple(sys.input_labels), tuple(sys.output_labels),
                          tuple(sys.state_labels))
    if isinstance(sys, SystemData):
        if sys.dt is not None and not discrete:
            raise InputError(name, f"must be continuous-time, got a sampled system (dt={sys.dt})")
        dt_sd = None if sys.dt is None else check_dt(f"{name}.dt" if dt_name is None else dt_name, sys.dt,
                                                     continuous_ok=False)
        return SystemData(*_tuple_data(name, sys.matrices()), dt_sd, sys.input_labels, sys.output_labels,
                          sys.state_labels)
    if isinstance(sys, (tuple, list)) and len(sys) in (3, 4):
        return SystemData(*_tuple_data(name, sys), None)
    raise InputTypeError(name, "expected a control.StateSpace, control.TransferFunction or (A, B, C[, D]) tuple, "
                               f"got {type(sys).__name__}")


def system_data(name: str, sys: Any, *, discrete: bool = True) -> SystemData:
    """The design layer's view of :func:`read_system`: a :class:`SystemData` (signal names kept),
    a bad period of the system named ``<name>.dt``."""
    return read_system(name, sys, discrete=discrete)


def sampled_ss_data(
    name: str, sys: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float | None]:
    """``(A, B, C, D, dt)`` of a continuous- or discrete-time system (:func:`read_system`; a bad
    period of the system is named ``name``: ``"sys: sample time must be ..."``)."""
    d = read_system(name, sys, dt_name=name)
    return d.A, d.B, d.C, d.D, d.dt


def ss_data(name: str, sys: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C, D)`` of a continuous-time system (:func:`read_system` with ``discrete=False``)."""
    return read_system(name, sys, discrete=False).matrices()
