"""Planning on the physics manifold: the problem, the metric, propagation, the planners, shortcutting, plans."""
