# Low clutter (the paper's Fig. 6): nothing stands between the target and the goal, so
# the target can be pushed straight into the goal region.
format: rearrangement-scene/1
name: low_clutter
robot: {model: wam7}
table: {position: [0.5, 0.0], size: [0.6, 0.8], height: 0.74}
push_height: 0.08
objects:
  - {name: target, shape: box, size: [0.08, 0.08, 0.18], pose: [0.62, 0.22, 0.0], mass: 0.3, color: "#2ca02c"}
  - {name: can, shape: cylinder, size: [0.033, 0.12], pose: [0.72, -0.25, 0.0], mass: 0.35, color: "#d62728"}
goal: {object: target, position: [0.32, -0.22], radius: 0.1}
