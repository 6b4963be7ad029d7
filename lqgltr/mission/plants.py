"""Table 1 on two plants: the design model (2.1) and the nonlinear Prestero (2001) REMUS model.

The LQG/LTR compensators of Okamoto et al. (2004) are designed on the linear model (2.1); flying
the same compensators on the nonlinear 3-DOF horizontal-plane model of Prestero (2001) — from
which (2.1) is a linearization — is the honest robustness test (issue 4: "report both").
:func:`run_table1_both` runs the six Table 1 missions on the study's plant and on its
counterpart with the *same* seeds, so each pair of runs sees the same current realization,
noise and mine field: the difference is the plant alone. See docs/mission.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lqgltr.mission.config import MissionSpec
from lqgltr.mission.controller import MissionControllers
from lqgltr.mission.run import Table1Result, run_table1
from lqgltr.mission.setup import check_inputs

__all__ = ["PlantComparison", "counterpart_spec", "run_table1_both"]


def counterpart_spec(spec: MissionSpec) -> MissionSpec:
    """The mission of ``spec`` on the other plant: ``"linear"`` (2.1) <-> ``"nonlinear"`` (Prestero 2001).

    Everything else (field, formation, current, sensor, coefficients set, perturbation factors,
    ``acceptance_radius``) is kept, except ``coefficient_factors``, which only exist on the
    nonlinear plant and are dropped for the linear counterpart. With ``acceptance_radius`` unset, each plant gets its own
    computed circle of acceptance (:func:`lqgltr.mission.turning_radius`), as a mission planner
    would compute it for the vehicle it flies.
    """
    if not isinstance(spec, MissionSpec):
        raise ValueError(f"spec: expected MissionSpec, got {type(spec).__name__}")
    other = "nonlinear" if spec.plant == "linear" else "linear"
    update: dict = {"plant": other}
    if other == "linear":
        update["coefficient_factors"] = {}
    return MissionSpec.model_validate({**spec.model_dump(), **update})


def _fresh(seed: int | np.random.SeedSequence) -> int | np.random.SeedSequence:
    """An independent copy of ``seed`` (``SeedSequence.spawn`` advances its counter)."""
    if isinstance(seed, np.random.SeedSequence):
        return np.random.SeedSequence(entropy=seed.entropy, spawn_key=seed.spawn_key, pool_size=seed.pool_size,
                                      n_children_spawned=seed.n_children_spawned)
    return seed


@dataclass(frozen=True)
class PlantComparison:
    """Table 1 on the study's plant (``study``) and on the other plant (``counterpart``).

    Attributes
    ----------
    study, counterpart : Table1Result
        The six missions on ``study_plant`` and ``counterpart_plant``, same seeds.
    study_plant, counterpart_plant : {"linear", "nonlinear"}
    coefficients : str
        Prestero coefficient set of the nonlinear plant (``MissionSpec.coefficients``).
    """

    study: Table1Result
    counterpart: Table1Result
    study_plant: str
    counterpart_plant: str
    coefficients: str

    def by_plant(self) -> dict[str, Table1Result]:
        """``{"linear": ..., "nonlinear": ...}``."""
        return {self.study_plant: self.study, self.counterpart_plant: self.counterpart}

    def counterpart_json(self) -> dict:
        """The counterpart's Table 1 in the row format of :meth:`Table1Result.to_json_dict`.

        ``{"plant", "coefficients", "table1", "acceptance_radius_m", "time_savings"}``.
        """
        js = self.counterpart.to_json_dict()
        return {"plant": self.counterpart_plant, "coefficients": self.coefficients, "table1": js["table1"],
                "acceptance_radius_m": js["acceptance_radius_m"], "time_savings": js["time_savings"]}


def run_table1_both(spec: MissionSpec, controllers: MissionControllers,
                    seed: int | np.random.SeedSequence) -> PlantComparison:
    """The six Table 1 missions on the study's plant and on its counterpart, paired.

    Parameters
    ----------
    spec : MissionSpec
        The study's mission; ``spec.plant`` is the study's plant.
    controllers : MissionControllers
        The design's compensators (made on (2.1)), flown unchanged on both plants.
    seed : int or numpy.random.SeedSequence
        Both runs use it as :func:`lqgltr.mission.run_table1` does (mission ``k`` gets
        ``SeedSequence(seed).spawn(6)[k]``), so case ``k`` has the same current, noise and
        mines on both plants. A ``SeedSequence`` is copied, not advanced.

    Returns
    -------
    PlantComparison
    """
    spec = check_inputs(spec, controllers, "single", False)
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer, np.random.SeedSequence)):
        raise ValueError(f"seed: must be an int >= 0 or a SeedSequence, got {seed!r}")
    other = counterpart_spec(spec)
    study = run_table1(spec, controllers, _fresh(seed))
    counterpart = run_table1(other, controllers, _fresh(seed))
    return PlantComparison(study=study, counterpart=counterpart, study_plant=spec.plant,
                           counterpart_plant=other.plant, coefficients=spec.coefficients)
