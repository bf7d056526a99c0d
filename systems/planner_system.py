"""PlannerSystem: the planners of ``planning/`` as a Drake source of waypoints."""

from __future__ import annotations

from typing import Any

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.common.value import AbstractValue, Value
from pydrake.systems.framework import LeafSystem

import systems.gcs_planner  # noqa: F401  (registers the gcs planner)
from planning.cost import RobotSpeeds, TravelCost
from planning.errors import PlanningError
from planning.maps import MapSpec
from planning.planners import PlanResult, plan, planner_names


def seed_from_uniform(u: float) -> int:
    """A planner seed in [0, 2^31) from a uniform draw in [0, 1)."""
    return int(np.clip(u, 0.0, 1.0 - 1e-12) * 2**31)


class PlannerSystem(LeafSystem):
    """Plans once, at initialisation, and outputs the waypoints.

    The plan runs in an initialisation event (``Simulator.Initialize()``). Its
    seed comes from the ``seed_draw`` random input (uniform, fed by a Drake
    RandomSource), so it follows the diagram's seed set with
    ``SetRandomContext``; when that port is unconnected, ``default_seed`` is used.

    .. pydrake_system::
        name: PlannerSystem
        input_ports:
        - seed_draw (random, uniform; optional)
        output_ports:
        - waypoints

    ``waypoints`` is abstract: an N x 2 array [m] from start to goal (empty before
    initialisation).

    Args:
        spec: the map to plan on.
        planner: any name of :func:`planning.planners.planner_names`.
        aco_options: overrides of the ant colony parameters (used by the ant colonies only).
        default_seed: the seed when ``seed_draw`` is unconnected.
        speeds: the robot's speeds and crossing time of the cost model (on a map with
            water the planners minimise travel time; default the default robot's).
    """

    def __init__(self, spec: MapSpec, planner: str, aco_options: dict[str, Any] | None = None,
                 default_seed: int = 0, speeds: RobotSpeeds | None = None):
        super().__init__()
        if planner not in planner_names():
            raise PlanningError(f"planner.kind: unknown planner {planner!r}; "
                                f"choose from {', '.join(planner_names())}")
        self._spec = spec
        self._planner = planner
        self._aco_options = dict(aco_options or {})
        self._default_seed = default_seed
        self._cost = TravelCost.for_map(spec, speeds)
        self._seed_port = self.DeclareVectorInputPort(
            "seed_draw", 1, random_type=RandomDistribution.kUniform)
        self._plan_index = self.DeclareAbstractState(AbstractValue.Make(None))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._plan)
        self._waypoints_port = self.DeclareAbstractOutputPort(
            "waypoints", lambda: Value(np.zeros((0, 2))), self._calc_waypoints,
            prerequisites_of_calc={self.abstract_state_ticket(self._plan_index)})

    def get_seed_input_port(self):
        return self._seed_port

    def get_waypoints_output_port(self):
        return self._waypoints_port

    def seed(self, context) -> int:
        """The planner's seed in this context."""
        if self._seed_port.HasValue(context):
            return seed_from_uniform(float(self._seed_port.Eval(context)[0]))
        return self._default_seed

    def _plan(self, context, state) -> None:
        options = self._aco_options if self._planner in ("aco", "improved-aco") else None
        result = plan(self._spec, self._planner, seed=self.seed(context), aco_options=options,
                      cost=self._cost)
        result.graph = None  # keep the state small and copyable
        state.get_mutable_abstract_state(self._plan_index).set_value(result)

    def get_plan(self, context) -> PlanResult | None:
        """The plan made at initialisation, or None before it."""
        return context.get_abstract_state(self._plan_index).get_value()

    def _calc_waypoints(self, context, output) -> None:
        result = self.get_plan(context)
        output.set_value(np.zeros((0, 2)) if result is None else np.asarray(result.path))
