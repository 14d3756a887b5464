"""Draw the README's workbench pictures in headless Chromium (software WebGL).

On ``scenes/high_clutter.yaml`` the workbench plans (the default planner, push_rrt, seed 0, one search,
so its tree is drawn and dimmed once it solves), then:

* ``docs/images/workbench.png``: the Player at the middle of the longest push, the tree, the contact timeline;
* ``docs/images/workbench_scrub.gif``: the plan scrubbed from start to end (half size, about 3 s);
* ``docs/images/workbench_run.png``: the plan executed in MuJoCo (open-loop), the run shown like a plan, its
  paths solid beside the planned ones dashed (needs the mujoco extra; skipped without it).

Usage: ``.venv/bin/python tools/make_screenshot.py [--out docs/images] [--seed 0]``
"""

from __future__ import annotations

import argparse
import importlib.util
import io
import sys
from pathlib import Path

from workbench.app import free_port, serve

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from chromium import CHROMIUM, LAUNCH_ARGS, wait

VIEWPORT = {"width": 1280, "height": 760}


def _close_notices(page) -> None:
    for close in page.locator(".mantine-Notification-root button").all():  # viser's software-WebGL notice
        close.click()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "images")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--frames", type=int, default=24, help="frames of the scrubbing GIF")
    args = parser.parse_args()
    from PIL import Image
    from playwright.sync_api import sync_playwright

    port = free_port()
    app = serve(ROOT / "scenes" / "high_clutter.yaml", port=port, block=False)
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=LAUNCH_ARGS)
            page = browser.new_page(viewport=VIEWPORT)
            page.goto(f"http://127.0.0.1:{port}")
            page.get_by_role("tab", name="Player").wait_for(timeout=30000)
            with app.lock:   # the default planner (push_rrt) with its own settings, as the Plan tab starts
                app.plan_tab.budget.value = 120.0
                app.plan_tab.seed.value = args.seed
                app.plan_tab.workers.value = 1
                app.plan_tab.plan()
            wait(lambda: app.state.job is not None and not app.state.busy, 150, "the plan")
            if not (app.history and app.history[-1].success):
                raise SystemExit(f"seed {args.seed} did not solve high_clutter in 120 s: pick another --seed"
                                 f" ({app.history[-1].why() if app.history else 'no plan'})")
            page.get_by_role("tab", name="Player").click()
            pb = app.playback
            longest = max(pb.intervals, key=lambda c: c.end - c.start)
            t = float(pb.times[(longest.start + longest.end) // 2])
            app.render_time(t)
            page.wait_for_timeout(2500)
            _close_notices(page)
            page.wait_for_timeout(500)
            page.screenshot(path=str(args.out / "workbench.png"))
            print(f"wrote {args.out / 'workbench.png'} (t = {t:.2f} s, {longest.a} on {longest.b})")

            frames = []
            for k in range(args.frames):
                app.render_time(pb.duration * k / (args.frames - 1))
                page.wait_for_timeout(350)
                shot = Image.open(io.BytesIO(page.screenshot())).convert("RGB")
                frames.append(shot.resize((shot.width // 2, shot.height // 2), Image.LANCZOS)
                              .quantize(colors=128, method=Image.Quantize.MEDIANCUT))
            gif = args.out / "workbench_scrub.gif"
            frames[0].save(gif, save_all=True, append_images=frames[1:], duration=140, loop=0, optimize=True)
            print(f"wrote {gif} ({len(frames)} frames, {gif.stat().st_size / 1e6:.1f} MB)")

            if importlib.util.find_spec("mujoco") is not None:
                with app.lock:
                    app.player.execute()
                wait(lambda: app.state.showing_run, 120, "the MuJoCo run")
                run = app.state.run
                app.render_time(run.states[len(run.states) * 2 // 3].t)
                page.wait_for_timeout(2000)
                _close_notices(page)
                page.wait_for_timeout(300)
                page.screenshot(path=str(args.out / "workbench_run.png"))
                print(f"wrote {args.out / 'workbench_run.png'}")
            browser.close()
    finally:
        app.close()
        app.server.stop()


if __name__ == "__main__":
    main()
