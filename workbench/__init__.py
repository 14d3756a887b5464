"""The rearrangement workbench: a viser app to author scenes, plan, scrub and shortcut plans.

It holds views and wiring only: all planning runs in :mod:`planner`, in a background process.
Start it with ``rearrange workbench [SCENE]``; the app itself is :class:`workbench.app.Workbench`.
Importing this package does not import viser (the headless pieces live in
:mod:`workbench.editor`, :mod:`workbench.files`, :mod:`workbench.jobs` and
:mod:`workbench.playback`).
"""
