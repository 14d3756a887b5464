"""A plan, or a MuJoCo run of one, as one self-contained HTML page that plays it from disk, with no server.

The plan is drawn on a private, short-lived viser server on loopback (no browser sees it
happen) while viser's scene serializer records the frames; the page embeds the recording and
viser's client, and a panel of our own: the plan's statistics, the legend of what is drawn, and
the contact timeline (:mod:`.timeline`) whose cursor follows the recording's playback slider (a
few lines of inline script; the recording runs in plan time, so its time is the plan's). A run
(``stats.run`` set: :func:`planner.execution.executed_plan`) is titled as a MuJoCo run of its plan.
"""

from __future__ import annotations

from html import escape

import numpy as np
import viser

from planner import PlanResult, build_robot

from .camera import frame_camera
from .net import free_port
from .playback import Playback
from .timeline import link_rows, timeline_svg
from .view import SceneView

__all__ = ["export_recording", "recording_title"]


def export_recording(plan: PlanResult, rate: float = 20.0) -> str:
    """Return an HTML page that plays ``plan`` at about ``rate`` frames per second of plan time."""
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        frame_camera(server, plan.scene)
        view = SceneView(server.scene, build_robot(plan.scene))
        view.draw_scene(plan.scene)
        pb = Playback(plan, view.robot)
        view.draw_paths(pb.object_paths())
        serializer = server.get_scene_serializer()
        dt = float(np.median(np.diff(pb.times))) if len(pb) > 1 else 1.0
        step = max(1, int(round((1.0 / rate) / max(dt, 1e-9))))
        indices = list(range(0, len(pb), step))
        if indices[-1] != len(pb) - 1:
            indices.append(len(pb) - 1)
        previous_t = pb.times[indices[0]]
        for i in indices:
            f = pb.frame(i)
            serializer.insert_sleep(max(0.0, f.t - previous_t))
            previous_t = f.t
            view.set_robot(f.q, f.links)
            view.set_objects(f.poses, f.objects)
        serializer.insert_sleep(1.0)
        return _with_panel(serializer.as_html(), plan, pb)
    finally:
        server.stop()


_PANEL_SCRIPT = """
(function () {
  var svg = document.querySelector('#plan-panel svg.contact-timeline');
  var cursor = svg && svg.querySelector('line.cursor');
  if (!cursor) return;
  var left = parseFloat(svg.dataset.left), inner = parseFloat(svg.dataset.inner);
  var duration = parseFloat(svg.dataset.duration);
  function follow() {
    var slider = document.querySelector('[role="slider"][aria-valuenow]');
    if (slider) {
      var t = Math.min(Math.max(parseFloat(slider.getAttribute('aria-valuenow')) || 0, 0), duration);
      var x = (left + inner * t / duration).toFixed(1);
      cursor.setAttribute('x1', x); cursor.setAttribute('x2', x); cursor.setAttribute('data-t', t.toFixed(3));
      var label = svg.querySelector('text.cursor-label');
      if (label) {
        label.textContent = t.toFixed(1) + ' s';
        label.setAttribute('x', Math.min(parseFloat(x) + 3, inner + left));
      }
    }
  }
  setInterval(follow, 100);
  document.getElementById('plan-panel-toggle').onclick = function () {
    var body = document.getElementById('plan-panel-body');
    body.style.display = body.style.display === 'none' ? '' : 'none';
  };
})();
"""


def recording_title(plan: PlanResult) -> str:
    """What the recording shows and how it ended: ``"push_rrt plan, solved"``, or for a MuJoCo run
    ``"closed-loop MuJoCo run of its push_rrt plan, reached the goal"``."""
    run = plan.stats.run
    if run is None:
        return f"{plan.algorithm} plan, {'solved' if plan.success else 'not solved'}"
    verdict = "reached the goal" if plan.success else f"missed the goal by {100 * run.goal_distance:.1f} cm"
    return f"{'closed' if run.closed_loop else 'open'}-loop MuJoCo run of its {plan.algorithm} plan, {verdict}"


def _with_panel(page: str, plan: PlanResult, pb: Playback) -> str:
    """The recording's page with the plan's panel (statistics, legend, timeline) before its ``</body>``."""
    scene, goal = plan.scene, pb.goal_object
    svg = timeline_svg(pb.intervals, link_rows(pb.link_names, [pb.intervals]), pb.duration, 0.0, pb.colors, goal)
    stat_rows, run = pb.stat_rows(), plan.stats.run
    if run is not None:
        stat_rows.insert(0, ("executed plan", f"{run.plan_states} states, {run.plan_actions} actions"))
        if run.closed_loop:
            stat_rows.insert(1, ("corrections", f"{run.repairs} repairs · {run.replans} replans · {run.retreats} retreats"))
    rows = "".join(f"<tr><td>{escape(k)}</td><td>{escape(v)}</td></tr>" for k, v in stat_rows)
    objects = "".join(f"<span style='color:{escape(o.color)}'>■</span> {escape(o.name)}"
                      f"{' (goal object)' if o.name == goal else ''} " for o in scene.objects)
    title = recording_title(plan)
    panel = (
        "<div id='plan-panel' style='position:fixed;right:8px;top:8px;z-index:1000;max-width:440px;"
        "background:rgba(255,255,255,0.93);border:1px solid #ccc;border-radius:6px;padding:6px 8px;"
        "font:12px sans-serif;color:#222'>"
        f"<div><b>{escape(scene.name)}</b>: {escape(title)} "
        "<button id='plan-panel-toggle' style='float:right;font-size:11px'>hide / show</button></div>"
        "<div id='plan-panel-body'>"
        f"<table class='plan-stats' style='border-collapse:collapse;margin:4px 0'>{rows}</table>"
        f"<div class='legend'>{objects}<br>links in contact are green; lines on the table: the objects' paths; "
        "the disc: the goal region</div>"
        "<div style='margin-top:4px'><b>Contacts per link</b> (outlined: the goal object; hover a bar)</div>"
        f"{svg}</div></div><script>{_PANEL_SCRIPT}</script>")
    page = page.replace("<title>Viser</title>", f"<title>{escape(f'{scene.name}: {title}')}</title>", 1)
    at = page.rfind("</body>")
    return page[:at] + panel + page[at:] if at >= 0 else page + panel
