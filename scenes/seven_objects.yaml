# Seven movable objects (the upper end of the paper's 1-7 object scenes): the target and
# six pieces of clutter spread between it and the goal.
format: rearrangement-scene/1
name: seven_objects
robot: {model: wam7}
table: {position: [0.5, 0.0], size: [0.6, 0.8], height: 0.74}
push_height: 0.08
objects:
  - {name: target, shape: box, size: [0.08, 0.08, 0.18], pose: [0.74, 0.15, 0.0], mass: 0.3, color: "#2ca02c"}
  - {name: blue_box, shape: box, size: [0.1, 0.14, 0.16], pose: [0.58, 0.04, 0.3], mass: 0.5, color: "#1f77b4"}
  - {name: red_can, shape: cylinder, size: [0.033, 0.12], pose: [0.62, 0.28, 0.0], mass: 0.35, color: "#d62728"}
  - {name: bowl, shape: mesh, mesh: ../static/meshes/bowl.stl, scale: 1.0, pose: [0.45, -0.12, 0.0], mass: 0.4, pressure: rim, color: "#7f7f7f"}
  - {name: bottle, shape: cylinder, size: [0.035, 0.25], pose: [0.74, -0.1, 0.0], mass: 0.4, color: "#17becf"}
  - {name: juice, shape: box, size: [0.06, 0.09, 0.2], pose: [0.62, -0.3, -0.5], mass: 0.45, color: "#ff7f0e"}
  - {name: mug, shape: cylinder, size: [0.04, 0.1], pose: [0.46, 0.32, 0.0], mass: 0.3, pressure: rim, color: "#9467bd"}
goal: {object: target, position: [0.32, -0.22], radius: 0.1}
