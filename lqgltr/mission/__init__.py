"""Batched platoon mission simulator (Okamoto et al. 2004, sections III-IV, Table 1).

Public API: :class:`MissionSpec` (``mission:`` section of a study YAML),
:class:`MissionControllers` / :func:`controllers_from_design`, :func:`run_mission`,
:func:`run_batch`, :func:`run_table1`, :func:`turning_radius`, :func:`run_table1_both` /
:class:`PlantComparison` (Table 1 on the design model (2.1) and on the nonlinear Prestero plant). See docs/mission.md.

The names are loaded on first use (:mod:`lqgltr._lazy`): importing the package, or its
light :mod:`lqgltr.mission.config` schema, does not compile or import the numba kernel.
"""

from __future__ import annotations

from lqgltr._lazy import lazy_attributes

_LAZY = {
    "MissionSpec": "lqgltr.mission.config",
    "MissionControllers": "lqgltr.mission.controller",
    "controllers_from_design": "lqgltr.mission.controller",
    "discretize_compensator": "lqgltr.mission.controller",
    "SCENARIOS": "lqgltr.mission.guidance",
    "mission_path": "lqgltr.mission.guidance",
    "PlantComparison": "lqgltr.mission.plants",
    "counterpart_spec": "lqgltr.mission.plants",
    "run_table1_both": "lqgltr.mission.plants",
    "BatchResult": "lqgltr.mission.run",
    "MissionResult": "lqgltr.mission.run",
    "Table1Result": "lqgltr.mission.run",
    "run_batch": "lqgltr.mission.run",
    "run_mission": "lqgltr.mission.run",
    "run_table1": "lqgltr.mission.run",
    "turning_radius": "lqgltr.mission.simulate",
}

__all__ = sorted(_LAZY)  # noqa: PLE0605 - from the lazy map

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
