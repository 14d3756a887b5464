"""Planning on the physics manifold: the problem, the metric, propagation, the planners, shortcutting, plans.

* :mod:`.problem`: :class:`~.problem.PlanningProblem`, a scene made ready to plan in, built once;
* :mod:`.metric`, :mod:`.sampling`, :mod:`.propagation`: the parts of the paper's Algs. 1 and 2;
* :mod:`.search`: budgets, cancelling, progress and result assembly, shared by every planner;
* :mod:`.registry`: the planners; :mod:`.rrt` (``pc_rrt``, ``static_rrt``), :mod:`.darrt`
  (``darrt``), :mod:`.peers.ompl_rrt` (``ompl_rrt``) and :mod:`.robust` (``robust_push_rrt``) register themselves
  when imported here;
* :mod:`.shortcut`, :mod:`.replay`: Sec. IV; :mod:`.plan_file`: plan files; :mod:`.analysis`:
  what happens along a plan; :mod:`.types`: the values all of these pass around.
"""

# The built-in planners register themselves on import, in this order (the paper's first).
from . import rrt  # noqa: F401, I001  (pc_rrt, static_rrt)
from . import darrt  # noqa: F401, I001  (darrt)
from .peers import ompl_rrt  # noqa: F401  (ompl_rrt; ompl itself is imported only when it runs)
from . import robust  # noqa: F401, I001  (robust_push_rrt)
