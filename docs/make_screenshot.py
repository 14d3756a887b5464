"""Draw the README's workbench screenshot: high_clutter, a PC-RRT plan (seed 0), mid-push.

Plans (about 10 s), opens the plan in the workbench, moves **Time** to the middle of the
longest contact, and photographs the page in Debian's Chromium (software WebGL).

Usage: ``.venv/bin/python docs/make_screenshot.py [--out docs/workbench.png]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import planner
from workbench.app import free_port, serve

ROOT = Path(__file__).resolve().parent.parent
ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "workbench.png")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    scene = planner.load_scene(ROOT / "scenes" / "high_clutter.yaml")
    plan = planner.plan(scene, time_budget=120, seed=args.seed)
    if not plan.success:
        raise SystemExit(f"seed {args.seed} did not solve high_clutter: pick another --seed")
    port = free_port()
    app = serve(ROOT / "scenes" / "high_clutter.yaml", port=port, block=False)
    try:
        app.open_plan(plan)
        pb = app.playback
        longest = max(pb.intervals, key=lambda c: c.end - c.start)
        t = float(pb.times[(longest.start + longest.end) // 2])
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
            page = browser.new_page(viewport={"width": 1280, "height": 760})
            page.goto(f"http://127.0.0.1:{port}")
            page.get_by_role("tab", name="Player").wait_for(timeout=30000)
            page.get_by_role("tab", name="Player").click()
            app.render_time(t)
            page.wait_for_timeout(2500)
            for close in page.locator(".mantine-Notification-root button").all():  # viser's software-WebGL notice
                close.click()
            page.wait_for_timeout(500)
            page.screenshot(path=str(args.out))
            browser.close()
        print(f"wrote {args.out} (t = {t:.2f} s, {longest.a} on {longest.b})")
    finally:
        app.close()
        app.server.stop()


if __name__ == "__main__":
    main()
