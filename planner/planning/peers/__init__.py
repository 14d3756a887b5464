"""Peer planners: well-kept third-party planners driven by this package's physics, for comparison.

* :func:`plan_ompl_rrt` (``ompl_rrt``): OMPL's control-based RRT (``ompl.control.RRT``) with our
  :class:`~planner.planning.propagation.Propagator` as its state propagator and our validity check.
  Needs the optional ``ompl`` package (``pip install 'whole-arm-rearrangement[peers]'``); it is
  imported only when the planner runs.
"""

from __future__ import annotations

from .ompl_rrt import OMPL_MISSING, plan_ompl_rrt

__all__ = ["OMPL_MISSING", "plan_ompl_rrt"]
