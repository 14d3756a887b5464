"""Memory stays flat across 20 plan–scrub–shortcut cycles of the workbench (bounded in time)."""

from __future__ import annotations

import multiprocessing
import shutil
import time
from pathlib import Path

from workbench.app import free_port, serve

DATA = Path(__file__).parent / "data"


def _rss_mib() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


def test_memory_stays_flat_over_20_plan_scrub_shortcut_cycles(tmp_path: Path) -> None:
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    shutil.copy(DATA / "first_push.yaml", scenes)
    app = serve(scenes / "first_push.yaml", port=free_port(), scenes=scenes, plans=tmp_path / "plans", block=False)
    try:
        app.player.shortcut_budget.value = 0.5
        rss = []
        started = time.monotonic()
        for cycle in range(20):
            app.plan()
            assert app.wait_idle(60), "plan did not finish"
            assert app.events[-1] == ("plan:done", True), app.events[-1]
            for t in app.playback.times[::2]:
                app.render_time(float(t))
            app.shortcut()
            assert app.wait_idle(60), "shortcut did not finish"
            assert app.events[-1][0] == "shortcut:done", app.events[-1]
            app.undo_shortcut()
            rss.append(_rss_mib())
            assert time.monotonic() - started < 400, f"soak too slow: {cycle + 1} cycles in {time.monotonic() - started:.0f} s"
        # The first cycles warm caches (imports, Pinocchio models); after that nothing may accumulate.
        growth = rss[-1] - rss[4]
        assert growth < 20.0, f"RSS grew {growth:.1f} MiB from cycle 5 to 20: {[round(r) for r in rss]}"
        assert len(app.events) == 40
        assert not [p for p in multiprocessing.active_children() if p.name.startswith("workbench-")]
    finally:
        app.close()
        app.server.stop()
