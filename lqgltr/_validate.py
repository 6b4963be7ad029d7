"""Argument checking shared by every public function.

Every check raises :class:`~lqgltr.errors.InputError` (a :class:`ValueError`) with a one-line
message that names the argument and says what is wrong, so that the CLI can print it as is.
Reading a whole system argument is :func:`lqgltr.lti.read_system`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from lqgltr.errors import InputError

__all__ = [
    "SYM_TOL",
    "as_matrix",
    "as_vector",
    "check_pd",
    "check_psd",
    "check_symmetric",
    "frequencies",
    "real_array",
    "real_number",
    "weight",
]

#: Relative asymmetry ``||M - M.T|| / max(1, ||M||)`` accepted (and removed) by
#: :func:`check_symmetric`. python-control's ``lqe`` rejects covariances that are asymmetric
#: only by round-off; we symmetrize them instead, and refuse real asymmetry.
SYM_TOL = 1e-8


def as_matrix(name: str, value: Any, shape: tuple[int | None, int | None] | None = None) -> np.ndarray:
    """Return ``value`` as a finite, real, 2-D float array.

    Scalars become 1x1 and 1-D arrays become row vectors only when ``shape`` asks for one row.

    Parameters
    ----------
    name : str
        Argument name used in error messages.
    value : array_like
        The matrix.
    shape : tuple of (int or None), optional
        Required shape; ``None`` in a position accepts any size.

    Raises
    ------
    ValueError
        If the value is not numeric, not 2-D, has NaN/inf entries, is complex with a
        non-zero imaginary part, or has the wrong shape.
    """
    try:
        arr = np.array(value, dtype=complex if np.iscomplexobj(value) else float)
    except (TypeError, ValueError) as exc:
        raise InputError(name, f"not a numeric matrix ({exc})") from None
    if np.iscomplexobj(arr):
        if np.any(np.abs(arr.imag) > 0):
            raise InputError(name, "must be real, got complex entries")
        arr = arr.real.astype(float)
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    elif arr.ndim == 1:
        if shape is not None and shape[0] == 1:
            arr = arr.reshape(1, -1)
        elif shape is not None and shape[1] == 1:
            arr = arr.reshape(-1, 1)
        elif arr.size == 0:
            arr = arr.reshape(0, 0)
        else:
            raise InputError(name, f"must be a 2-D matrix, got a 1-D array of length {arr.size}")
    elif arr.ndim > 2:
        raise InputError(name, f"must be a 2-D matrix, got {arr.ndim} dimensions")
    if not np.all(np.isfinite(arr)):
        raise InputError(name, "contains NaN or inf")
    if shape is not None:
        for axis, want in enumerate(shape):
            if want is not None and arr.shape[axis] != want:
                raise InputError(name, f"expected shape {_fmt_shape(shape)}, got {arr.shape[0]}x{arr.shape[1]}"
                )
    return arr


def as_vector(name: str, value: Any, length: int | None = None, *, positive: bool = False) -> np.ndarray:
    """Return ``value`` as a finite 1-D float array (scalars become length 1)."""
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError) as exc:
        raise InputError(name, f"not numeric ({exc})") from None
    if arr.ndim != 1:
        raise InputError(name, f"must be 1-D, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(name, "contains NaN or inf")
    if length is not None and arr.size != length:
        raise InputError(name, f"expected {length} values, got {arr.size}")
    if positive and np.any(arr <= 0):
        raise InputError(name, "all values must be > 0")
    return arr


#: Most frequencies any function that takes ``omega`` evaluates (issue 25: ``sigma`` ran 130 s on
#: 5e7 of them). For the largest plant the bounds allow (100 states, 10 inputs and outputs) a
#: 100,000-point ``sigma`` takes about 20 s and its response stack 160 MB; a plot is about 1000
#: pixels wide and the default grids have 400-600 points, so the bound costs no real use.
MAX_FREQUENCIES = 100_000


def frequencies(name: str, value: Any, *, positive: bool = False) -> np.ndarray:
    """A user frequency grid [rad/s]: finite, non-negative (``positive``: > 0), 1 to
    :data:`MAX_FREQUENCIES` values; refused with an :class:`InputError` naming ``name``."""
    if isinstance(value, (str, bytes)) or value is None or isinstance(value, Mapping):
        raise InputError(name, f"must be a sequence of frequencies in rad/s, got {type(value).__name__}")
    try:
        count = int(np.size(value))
    except (TypeError, ValueError):  # ragged: as_vector says so
        count = 0
    if count > MAX_FREQUENCIES:  # before evaluating anything
        raise InputError(name, f"{count:,} frequencies, more than {MAX_FREQUENCIES:,} "
                               "(lqgltr._validate.MAX_FREQUENCIES)")
    w = as_vector(name, value, positive=positive)
    if w.size == 0:
        raise InputError(name, "must contain at least one frequency")
    if np.any(w < 0):
        raise InputError(name, "frequencies must be >= 0 rad/s")
    return w


def real_number(name: str, value: Any, *, minimum: float | None = None, strict: bool = False) -> float:
    """``value`` as a float if it is a finite real number (not a bool), at least ``minimum``
    (above it when ``strict``); :class:`InputError` naming ``name`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or not math.isfinite(value):
        raise InputError(name, f"expected a finite number, got {value!r}")
    if minimum is not None and (value < minimum or (strict and value == minimum)):
        raise InputError(name, f"expected {'>' if strict else '>='} {minimum:g}, got {value!r}")
    return float(value)


def _fmt_shape(shape: tuple[int | None, int | None]) -> str:
    return "x".join("*" if s is None else str(s) for s in shape)


def check_symmetric(name: str, M: np.ndarray, tol: float = SYM_TOL) -> np.ndarray:
    """Return the symmetric part of square ``M``; refuse asymmetry beyond round-off.

    Raises
    ------
    ValueError
        If ``M`` is not square or ``||M - M^T||_F > tol * max(1, ||M||_F)``.
    """
    if M.shape[0] != M.shape[1]:
        raise InputError(name, f"must be square, got {M.shape[0]}x{M.shape[1]}")
    if not np.all(np.isfinite(M)):
        raise InputError(name, "contains NaN or inf")
    scale = max(1.0, float(np.linalg.norm(M)))
    asym = float(np.linalg.norm(M - M.T))
    if asym > tol * scale:
        raise InputError(name, f"must be symmetric (||M - M^T|| = {asym:.3g})")
    return 0.5 * (M + M.T)


def check_psd(name: str, M: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """Symmetrize ``M`` and require it positive semidefinite (eigenvalues >= -tol*||M||)."""
    S = check_symmetric(name, M)
    if S.size == 0:
        return S
    lam = np.linalg.eigvalsh(S)
    if lam.min() < -tol * max(1.0, float(np.abs(lam).max())):
        raise InputError(name, f"must be positive semidefinite (smallest eigenvalue {lam.min():.3g})")
    return S


def check_pd(name: str, M: np.ndarray) -> np.ndarray:
    """Symmetrize ``M`` and require it positive definite and well enough conditioned to invert."""
    S = check_symmetric(name, M)
    if S.size == 0:
        return S
    lam = np.linalg.eigvalsh(S)
    if lam.min() <= 1e-14 * max(1.0, float(np.abs(lam).max())):
        if lam.min() > 0:  # positive definite, but its inverse is round-off (issue 25: say so)
            raise InputError(name, f"ill-conditioned: smallest eigenvalue {lam.min():.3g} is at most 1e-14 x "
                                   f"max(1, largest {lam.max():.3g}), so its inverse is round-off")
        raise InputError(name, f"must be positive definite (smallest eigenvalue {lam.min():.3g})")
    return S


def real_array(name: str, value: object) -> np.ndarray:
    """``value`` as a real float array; strings, mappings, ragged or complex data refused."""
    if isinstance(value, (str, bytes, Mapping)) or value is None:
        raise InputError(name, f"must be a number or a numeric matrix, got {type(value).__name__}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise InputError(name, "not a numeric matrix (ragged or mixed rows)") from None
    if arr.dtype.kind in "c":
        if np.any(arr.imag != 0):
            raise InputError(name, "must be real, got complex entries")
        arr = arr.real
    if arr.dtype.kind not in "biuf":
        raise InputError(name, f"must be numeric, got entries of type {arr.dtype}")
    return arr.astype(float)


def weight(name: str, value: object, size: int) -> np.ndarray:
    """Expand a weight given as a scalar (times the identity), a list (its diagonal) or a
    ``size x size`` matrix: the one expansion of the API (``lqr``, ``kalman``, ``lqrd``) and of a
    study's ``Q``, ``R``, ``W0``, ``V`` (:func:`lqgltr.config_types.weight_matrix`).

    Symmetry and definiteness are checked by the caller (:func:`check_psd`, :func:`check_pd`).

    Raises
    ------
    InputError
        Not real numbers, NaN/inf, a diagonal of the wrong length or a matrix of the wrong shape.

    Examples
    --------
    >>> weight("R", [1, 2], 2)
    array([[1., 0.],
           [0., 2.]])
    """
    arr = real_array(name, value)
    if arr.ndim == 0:
        if not np.isfinite(arr):
            raise InputError(name, "contains NaN or inf")
        return float(arr) * np.eye(size)
    if arr.ndim == 1:
        if arr.size != size:
            raise InputError(name, f"expected {size} diagonal entries, got {arr.size}")
        return np.diag(as_vector(name, arr))
    if arr.ndim == 2 and arr.shape != (size, size):
        raise InputError(name, f"expected {size}x{size}, got {arr.shape[0]}x{arr.shape[1]}")
    return as_matrix(name, arr, (size, size))
