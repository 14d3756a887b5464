# Table edge (the paper's Fig. 5): a tall bottle stands near the table's edge beside the
# target's route to the goal. Pushing it off the table makes a state invalid, so the
# planner must keep it on the table while the arm sweeps past.
format: rearrangement-scene/1
name: table_edge
robot: {model: wam7}
table: {position: [0.5, 0.0], size: [0.6, 0.8], height: 0.74}
push_height: 0.08
objects:
  - {name: target, shape: box, size: [0.08, 0.08, 0.18], pose: [0.68, 0.12, 0.0], mass: 0.3, color: "#2ca02c"}
  - {name: bottle, shape: cylinder, size: [0.035, 0.25], pose: [0.5, -0.33, 0.0], mass: 0.4, color: "#1f77b4"}
  - {name: box, shape: box, size: [0.1, 0.06, 0.12], pose: [0.72, -0.2, 0.4], mass: 0.4, color: "#ff7f0e"}
goal: {object: target, position: [0.32, -0.22], radius: 0.1}
