"""Formation/speed-error augmentation of a plant (Okamoto et al. 2004, eqs. 3.3-3.8).

A follower adds the forward distance error ``e_x`` with ``e_x_dot = u_leader - u``
(eq. 3.3), giving (3.4)-(3.5); a leader adds the integral of the speed error
``e_x0 = int (u_ref - u) dt`` (eq. 3.6), giving (3.7)-(3.8). Both append one state, make it
an extra measured output, and enter the exogenous speed through ``E = e_{n+1}``:

.. math::

    \\dot x_a = \\begin{bmatrix} A & 0 \\\\ -e_k^T & 0 \\end{bmatrix} x_a
              + \\begin{bmatrix} B \\\\ 0 \\end{bmatrix} u
              + \\begin{bmatrix} 0 \\\\ 1 \\end{bmatrix} w, \\qquad
    y_a = \\begin{bmatrix} C & 0 \\\\ 0 & 1 \\end{bmatrix} x_a
        + \\begin{bmatrix} D \\\\ 0 \\end{bmatrix} u

where ``k`` is the index of the speed state and ``w`` the leader speed / speed reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from lqgltr._lazy import lazy_module
from lqgltr.lti import SystemData, is_statespace, ss_data

if TYPE_CHECKING:
    import control
else:  # built only when .plant or .full is read: augmenting needs arrays, not python-control
    control = lazy_module("control")

__all__ = ["AugmentedPlant", "augment_follower", "augment_leader", "augment_speed_error"]


@dataclass(frozen=True, eq=False)
class AugmentedPlant:
    """A plant with one appended error state.

    :attr:`plant` and :attr:`full` are built on first access: python-control is imported then,
    not by the augmentation, which works on arrays.

    Attributes
    ----------
    E : ndarray, shape (n + 1, 1)
        Exogenous input matrix (``e_{n+1}``).
    exogenous : str
        Name of the exogenous input (``"u_leader"`` or ``"u_ref"``).
    error_state : str
        Name of the appended state/output (``"e_x"`` or ``"e_x0"``).
    speed_state : int
        Index of the speed state integrated into the error.
    matrices : tuple of ndarray
        ``(A_a, B_a, C_a, D_a)`` of :attr:`plant`, read-only.
    labels : tuple of tuple of str
        ``(states, inputs, outputs)`` of :attr:`plant`.
    name : str
        Name of :attr:`plant` (``<plant>_<error_state>``).
    """

    E: np.ndarray
    exogenous: str
    error_state: str
    speed_state: int
    matrices: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    labels: tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]
    name: str

    @property
    def system(self) -> SystemData:
        """:attr:`plant` as a :class:`lqgltr.lti.SystemData` (its matrices and signal names),
        without python-control."""
        states, inputs, outputs = self.labels
        return SystemData(*self.matrices, None, tuple(inputs), tuple(outputs), tuple(states))

    @cached_property
    def plant(self) -> control.StateSpace:
        """``(A_a, B_a, C_a, D_a)``: control inputs only; outputs = original outputs + error."""
        states, inputs, outputs = self.labels
        return control.ss(*self.matrices, states=list(states), inputs=list(inputs), outputs=list(outputs),
                          name=self.name)

    @cached_property
    def full(self) -> control.StateSpace:
        """Same states and outputs, inputs ``[controls, exogenous]`` (``B = [B_a, E]``)."""
        Aa, Ba, Ca, Da = self.matrices
        states, inputs, outputs = self.labels
        return control.ss(Aa, np.hstack([Ba, self.E]), Ca, np.hstack([Da, np.zeros((Da.shape[0], 1))]),
                          states=list(states), inputs=list(inputs) + [self.exogenous], outputs=list(outputs),
                          name=f"{self.name}_full")


def _labels(sys: Any, n: int, m: int, p: int) -> tuple[list[str], list[str], list[str]]:
    if is_statespace(sys) or (isinstance(sys, SystemData) and sys.state_labels is not None):
        return list(sys.state_labels), list(sys.input_labels), list(sys.output_labels)
    return [f"x[{i}]" for i in range(n)], [f"u[{i}]" for i in range(m)], [f"y[{i}]" for i in range(p)]


def augment_speed_error(
    sys: Any, speed_state: int = 0, *, error_state: str = "e_x", exogenous: str = "w"
) -> AugmentedPlant:
    """Append ``e_dot = w - x[speed_state]`` as a state and output (general form of 3.3/3.6).

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction, lqgltr.lti.SystemData or (A, B, C[, D])
        Continuous-time plant (the signal names of a system or a SystemData are kept).
    speed_state : int
        Index of the state integrated into the error (the forward speed ``u``).
    error_state : str
        Name of the new state and output.
    exogenous : str
        Name of the exogenous input ``w``.

    Raises
    ------
    ValueError
        If ``sys`` is not a continuous-time system, has no states, ``speed_state`` is out of
        range, or a name collides with an existing label.
    """
    A, B, C, D = ss_data("sys", sys)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    if n == 0:
        raise ValueError("sys: must have at least one state")
    if isinstance(speed_state, bool) or not isinstance(speed_state, (int, np.integer)):
        raise ValueError(f"speed_state: must be an integer state index, got {speed_state!r}")
    k = int(speed_state)
    if not 0 <= k < n:
        raise ValueError(f"speed_state: must be in [0, {n - 1}], got {speed_state}")
    states, inputs, outputs = _labels(sys, n, m, p)
    for arg, label in (("error_state", error_state), ("exogenous", exogenous)):
        if not isinstance(label, str) or not label:
            raise ValueError(f"{arg}: must be a non-empty string, got {label!r}")
    if error_state in states or error_state in outputs:
        raise ValueError(f"error_state: {error_state!r} is already a state or output label of sys")
    if exogenous in inputs:
        raise ValueError(f"exogenous: {exogenous!r} is already an input label of sys")

    Aa = np.zeros((n + 1, n + 1))
    Aa[:n, :n] = A
    Aa[n, k] = -1.0
    Ba = np.vstack([B, np.zeros((1, m))])
    Ca = np.zeros((p + 1, n + 1))
    Ca[:p, :n] = C
    Ca[p, n] = 1.0
    Da = np.vstack([D, np.zeros((1, m))])
    E = np.zeros((n + 1, 1))
    E[n, 0] = 1.0

    base = sys.name if is_statespace(sys) else "plant"
    for M in (Aa, Ba, Ca, Da, E):
        M.setflags(write=False)
    labels = (tuple(states + [error_state]), tuple(inputs), tuple(outputs + [error_state]))
    return AugmentedPlant(E=E, exogenous=exogenous, error_state=error_state, speed_state=k,
                          matrices=(Aa, Ba, Ca, Da), labels=labels, name=f"{base}_{error_state}")


def augment_follower(sys: Any, speed_state: int = 0) -> AugmentedPlant:
    """Follower plant (3.4)-(3.5): state ``e_x`` with ``e_x_dot = u_leader - u`` (eq. 3.3).

    ``e_x`` (eq. 3.2) is the forward distance to the desired formation position; the leader
    speed ``u_leader`` is the exogenous input. For :func:`lqgltr.remus.paper_model` this
    reproduces the matrices of (3.4)/(3.5) with the resolved ``B``.
    """
    return augment_speed_error(sys, speed_state, error_state="e_x", exogenous="u_leader")


def augment_leader(sys: Any, speed_state: int = 0) -> AugmentedPlant:
    """Leader plant (3.7)-(3.8): state ``e_x0 = int (u_ref - u) dt`` (eq. 3.6).

    Structurally identical to :func:`augment_follower`; the exogenous input is the speed
    reference ``u_ref`` and the state is an integral of speed error, not a distance.
    """
    return augment_speed_error(sys, speed_state, error_state="e_x0", exogenous="u_ref")
