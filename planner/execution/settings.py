"""How plans are executed in MuJoCo: the perturbation a trial meets, the servos, and the closed loop's rules.

Every execution setting and tuning constant, with its default and unit (SI: metres, radians, seconds).
:class:`ExecutionSettings` says how a plan is followed; :class:`ClosedLoopSettings` when and how a
closed-loop execution corrects itself (:mod:`.closed_loop`); :class:`Perturbation` how far a trial's world
departs from the plan's (:mod:`.trials`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from ..errors import RearrangementError
from ..physics import Engine, TippingCheck
from ..planning.registry import DEFAULT_PLANNER, planner_info
from ..planning.settings import SampleValidity, is_safety_factor
from ..util import StrEnum

__all__ = [
    "EDGE_CREEP",
    "FALLEN",
    "MAX_SKIPS",
    "RETREAT_PAUSE",
    "RETREAT_SLOWDOWN",
    "STANDARD_PERTURBATION",
    "TOPPLED",
    "ClosedLoopSettings",
    "ExecutionSettings",
    "Perturbation",
    "Simulator",
    "parse_perturbation",
]


@dataclass(frozen=True)
class Perturbation:
    """How far a trial's world departs from the plan's: each draw is uniform in ± the spread.

    Attributes:
        friction: relative spread of every object's friction coefficients (0.2: scaled by 0.8 to 1.2).
        mass: relative spread of every object's mass.
        pose: m, the spread of every object's start position along x and along y.
    """

    friction: float = 0.0
    mass: float = 0.0
    pose: float = 0.0

    @property
    def any(self) -> bool:
        return bool(self.friction or self.mass or self.pose)


STANDARD_PERTURBATION = Perturbation(friction=0.2, mass=0.2, pose=0.005)
"""The perturbation robustness estimates, the workbench and the benchmarks use unless told otherwise: friction and
mass within ±20 %, start positions within ±5 mm."""


def parse_perturbation(text: str | None) -> Perturbation:
    """``"friction=0.2,mass=0.2,pose=0.005"`` → :class:`Perturbation`; one-line error otherwise."""
    if not text:
        return Perturbation()
    values: dict[str, float] = {}
    for part in str(text).split(","):
        key, _, value = part.partition("=")
        key = key.strip()
        if key not in ("friction", "mass", "pose"):
            raise RearrangementError(f"--perturb: unknown parameter {key!r} (friction, mass, pose), in {text!r}")
        try:
            v = float(value)
        except ValueError:
            raise RearrangementError(f"--perturb: {key} needs a number, got {value!r}") from None
        if not (math.isfinite(v) and v >= 0) or (key != "pose" and v >= 1):
            raise RearrangementError(f"--perturb: {key} needs a number >= 0{' and < 1' if key != 'pose' else ''}, got {v}")
        values[key] = v
    return Perturbation(**values)


class Simulator(StrEnum):
    """The engine that executes a plan."""

    MUJOCO = "mujoco"
    DRAKE_POINT = "drake_point"
    DRAKE_HYDROELASTIC = "drake_hydroelastic"


@dataclass(frozen=True)
class ExecutionSettings:
    """How a plan is followed in MuJoCo (SI units)."""

    slowdown: float = 2.0          # the plan's timing is stretched this much (quasistatic: slow)
    settle: float = 1.0            # s of simulated time held at the end before the run is judged
    timestep: float = 0.002        # s, MuJoCo's timestep
    kp: float | None = None        # N m / rad, the servos' stiffness; None: the arm's (its robot file's servo, else 20000)
    kv: float | None = None        # N m s / rad, the servos' damping; None: the arm's (its robot file's servo, else 600)
    # Damp the velocity error (a velocity servo fed the plan's joint velocities beside each position servo):
    # without it the damping acts on the joint velocity itself and the arm lags the plan by kv / kp · q̇.
    velocity_feedforward: bool = True
    # s of simulated time over which the fed-forward joint velocity passes from one plan step's to the next: the
    # centred difference (q(t + b/2) - q(t - b/2)) / b of the plan's piecewise-linear path, continuous, equal to
    # each step's slope at its middle when b is at most a step long. 0: the step's own slope, jumping at every
    # step (a jump is a torque step of kv times it, which a link touching an object passes on as a kick). The
    # position reference is the plan's path either way.
    velocity_blend: float = 0.0
    support_radius: float = 0.004  # m, the radius of the spheres each object stands on
    support_grid: int = 5          # uniform pressure: this many support spheres per side of the footprint's box
    # The support's outline on the footprint's outline, so that objects tip about their footprint's edge
    # (:func:`~.mjcf.support_layout`); False: inset by the spheres' radius and scaled with the rest.
    support_outline: bool = True
    # The engine that executes: MuJoCo (the default), or Drake's point or hydroelastic contact
    # (:mod:`.drake_sim`, the second engine of the model check; the extra ``drake``).
    simulator: Simulator = Simulator.MUJOCO


MAX_SKIPS = 8
"""Observed states in a row that no correction can start from, before the trial goes on open-loop."""

FALLEN = 0.05
"""m below the table top: an object's origin this low has fallen off the table."""

TOPPLED = 1.0
"""rad: an object tilted this far lies on its side (or upside down): the trial ends, as for a fall."""


@dataclass(frozen=True)
class ClosedLoopSettings:
    """When and how a closed-loop execution corrects itself (:mod:`.closed_loop`)."""

    threshold: float = 0.02
    """m: an object this far from its predicted position triggers a correction."""
    heading_threshold: float = 0.2
    """rad: an object turned this far from its predicted heading triggers one too."""
    period: float = 0.25
    """s of plan time between two looks at the objects."""
    max_replans: int = 10
    """new plans per trial at most."""
    planning_budget: float = 240.0
    """s (wall clock) of repairs and replans per trial in all."""
    replan_budget: float = 60.0
    """s: the time cap of one replan."""
    replan_iterations: int = 8000
    """the iteration budget of one replan (the same seed gives the same replan on any machine)."""
    algorithm: str = DEFAULT_PLANNER
    """the planner that replans."""
    correction_engine: Engine = Engine.COMPILED
    """the physics engine of repairs and replans. ``compiled``: the compiled engine, with the numerics new plans have
    (``PhysicsSettings``' defaults of ``pseudoinverse``, ``patch_ends`` and ``corner_snap``) and the plan's
    physical settings otherwise; a plan whose model the engine cannot run (another collision backend or contact
    normals) keeps its own physics. ``reference``: the plan's physics as recorded (a plan made before the
    compiled engine: the reference engine)."""
    replan_sampling: SampleValidity | None = None
    """what a replan's random states must satisfy (``PlannerSettings.sample_validity``); None: the replanner's
    default."""
    tilt_threshold: float = 0.05
    """rad: an object tilted this far from upright (MuJoCo shows it; the planar model cannot) is a drift."""
    max_retreats: int = 10
    """retreats per trial at most."""
    tipping: TippingCheck | None = TippingCheck()
    """the tipping check repairs and replans make (:meth:`~planner.physics.PhysicsSettings.with_tipping`): they
    refuse pushes that would tip an object over. None: no check (the plan's own physics)."""
    tilt_safety: float = 1.0
    """with ``tipping``: once an object has tilted, replans push it only at ``1 / tilt_safety`` of its tipping
    condition (``physics.tipping_safety_of``; MuJoCo has shown it tips more easily than the model says). A replan
    that finds nothing so is tried again without (the object may have to be pushed). 1: no such lesson."""

    def check(self) -> None:
        """Raise a one-line :class:`RearrangementError` for a threshold or bound that is not positive."""
        for name in ("threshold", "heading_threshold", "period", "planning_budget", "replan_budget", "tilt_threshold"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise RearrangementError(f"--{name.replace('_', '-')}: needs a positive number, got {value!r}")
        if self.tilt_threshold >= TOPPLED:
            raise RearrangementError(f"--tilt-threshold: needs a number below {TOPPLED:g} rad (an object tilted that far "
                                     f"has toppled over), got {self.tilt_threshold!r}")
        for name in ("max_replans", "replan_iterations", "max_retreats"):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 1):
                raise RearrangementError(f"--{name.replace('_', '-')}: needs a whole number >= 1, got {value!r}")
        for name, value in (("tipping_safety", None if self.tipping is None else self.tipping.safety),
                            ("tilt_safety", self.tilt_safety)):
            if value is not None and not is_safety_factor(value):
                raise RearrangementError(f"--{name.replace('_', '-')}: needs a number >= 1 (1: the tipping condition "
                                         f"itself), got {value!r}")
        planner_info(self.algorithm)  # an unknown planner: one line
        for name, choices, value in (("correction_engine", Engine, self.correction_engine),
                                     ("replan_sampling", SampleValidity, self.replan_sampling)):
            if value is not None and value not in set(choices):
                raise RearrangementError(f"--{name.replace('_', '-')}: needs one of {', '.join(choices)}, "
                                         f"got {value!r}")

    def to_dict(self) -> dict[str, object]:
        """Every setting by name, as plain values (enumerations are strings): what a run's report records."""
        return asdict(self)


EDGE_CREEP = 0.005
"""m: an object already nearer the table's edge than plans may go is a drift again only when it comes this much
nearer than the plan being followed was made for (else every look would replan around an object at rest there)."""

RETREAT_PAUSE = 2
"""Plan states the arm holds still before it backs off: the servos stop the push before they reverse it (an
instant reversal jerks the links into the tipping object they are meant to leave)."""
RETREAT_SLOWDOWN = 2
"""A retreat runs this many times slower than the motion it backs along."""

SAMPLE_PERIOD = 0.05
"""s of simulated time between two recorded states of a run (and two looks at the objects' tilt)."""
