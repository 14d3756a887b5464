"""Whether coal's answers depend on what the process did before: the same queries, cold and after a search.

Two freshly spawned processes ask coal the same 200 box-box distance and collision queries (fixed
shapes and random placements of seed 1). The first asks them first thing; the second after a short
PC-RRT search on the reference engine (``--scene``, ``--iterations``, seed 5), which runs coal's
narrow phase through Pinocchio's broad-phase managers. With a process-independent narrow phase the
two answer alike to the bit. This is why plans on the reference engine may part in the last bits when
replayed in a process with another history, and why the compiled engine, with its own narrow phase,
replays them the same everywhere. Usage::

    .venv/bin/python tools/coal_history.py [--scene scenes/low_clutter.yaml] [--iterations 50]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _queries() -> list[float]:
    import coal
    import numpy as np
    import pinocchio as pin

    rng = np.random.default_rng(1)
    out: list[float] = []
    for _ in range(200):
        placement = coal.Transform3s(pin.exp3(rng.normal(size=3)), rng.normal(0.0, 0.06, 3))
        shapes = (coal.Box(0.1, 0.04, 0.14), coal.Transform3s(), coal.Box(0.08, 0.08, 0.18), placement)
        distance = coal.DistanceResult()
        coal.distance(*shapes, coal.DistanceRequest(), distance)
        request = coal.CollisionRequest()
        request.enable_contact = True
        collision = coal.CollisionResult()
        coal.collide(*shapes, request, collision)
        out.append(distance.min_distance)
        out += collision.getContact(0).normal.tolist() if collision.isCollision() else []
    return out


def _run(scene: str | None, iterations: int) -> list[float]:
    if scene is not None:
        import planner
        from planner.planning.settings import settings_with

        settings = settings_with(planner.PlannerSettings(), "physics.engine=reference")
        planner.plan(planner.load_scene(scene), "pc_rrt", seed=5, time_budget=600, max_iterations=iterations,
                     workers=1, settings=settings)
    return _queries()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default=str(ROOT / "scenes" / "low_clutter.yaml"))
    parser.add_argument("--iterations", type=int, default=50)
    args = parser.parse_args(argv)
    if args.iterations < 1:
        parser.error(f"--iterations: must be at least 1, got {args.iterations}")
    if not Path(args.scene).is_file():
        parser.error(f"--scene: no such file: {args.scene}")
    context = mp.get_context("spawn")
    with context.Pool(1, maxtasksperchild=1) as pool:
        cold = pool.apply(_run, (None, 0))
    with context.Pool(1, maxtasksperchild=1) as pool:
        warm = pool.apply(_run, (args.scene, args.iterations))
    differ = [abs(a - b) for a, b in zip(cold, warm) if a != b]
    print(f"{len(differ)} of {len(cold)} numbers differ after a {args.iterations}-iteration search"
          + (f"; largest difference {max(differ):.3g}" if differ else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
