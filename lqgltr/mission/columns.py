"""The recorded variables of a mission: the one table of the kernel's output columns.

:mod:`lqgltr.mission.layout` indexes them by name for the kernel and its readers, and the
schema's memory estimate (:meth:`lqgltr.mission.config.MissionSpec.memory_estimate`) counts
them, so adding a recorded signal changes one tuple here (and the compiled kernel's field
tables). This module imports nothing: the study schema may read it.
"""

from __future__ import annotations

__all__ = ["REC_COLUMNS", "REC_RUN_COLUMNS"]

#: Recorded per-vehicle variables, in column order: position X, Y [m], heading psi [rad],
#: surge u [m/s], yaw rate r [rad/s], applied thrust [N] and rudder [rad], formation error
#: eX, eY [m] (desired minus actual, field axes; leader: 0), forward error e_x of (3.2)
#: (leader: its speed integral e_x0 of (3.6)), desired heading psi_d [rad], error of the
#: relative-position estimate rel_err [m], and the saturated rudder command rudder_cmd [rad] (the
#: input of the fin servo / rate limit; the same as rudder without them).
REC_COLUMNS: tuple[str, ...] = ("X", "Y", "psi", "u", "r", "thrust", "rudder", "eX", "eY", "e_x", "psi_d", "rel_err",
                                "rudder_cmd")
#: Recorded per-run variables: the leader's waypoint index and the current at the leader [m/s].
REC_RUN_COLUMNS: tuple[str, ...] = ("wp_index", "current_X", "current_Y")
