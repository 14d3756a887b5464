"""The rearrangement workbench: a viser app to author scenes, plan, scrub and shortcut plans.

It holds views and wiring only: all planning runs in :mod:`planner`, in a background process.
Start it with ``rearrange workbench [SCENE]``, or from Python with :func:`workbench.app.serve`.

* :mod:`workbench.app`: :class:`~workbench.app.Workbench`, the composition root, and ``serve``;
* :mod:`workbench.scene_tab`, :mod:`workbench.plan_tab`, :mod:`workbench.player_tab`,
  :mod:`workbench.files_tab`: one controller per tab;
* :mod:`workbench.state`: the explicit state (mode, plans, player time, running job);
* :mod:`workbench.ui`, :mod:`workbench.sequencer`: user events handled in the order they came;
* :mod:`workbench.editor`, :mod:`workbench.files`, :mod:`workbench.playback`: scene editing,
  the scenes and plans folders, scrubbing a plan (no viser);
* :mod:`workbench.jobs`, :mod:`workbench.worker`: the background process (no viser);
* :mod:`workbench.view`, :mod:`workbench.geometry`, :mod:`workbench.camera`: the 3D view;
* :mod:`workbench.recording`: a plan as a self-contained HTML page; :mod:`workbench.net`: a free port.

Importing this package does not import viser; the headless modules above never do.
"""
