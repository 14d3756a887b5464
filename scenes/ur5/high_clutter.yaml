# High clutter for the Universal Robots UR5 (the extra 'arms'): the WAM's high_clutter.yaml laid out on the UR5's
# workspace; the target stands behind a blue box, a red can and a grey bowl.
format: rearrangement-scene/1
name: ur5_high_clutter
robot: {model: ur5}
table: {position: [0.475, 0.0], size: [0.45, 0.8], height: 0.74}
push_height: 0.12
objects:
  - {name: target, shape: box, size: [0.08, 0.08, 0.18], pose: [0.64, 0.12, 0.0], mass: 0.3, color: "#2ca02c"}
  - {name: blue_box, shape: box, size: [0.1, 0.14, 0.16], pose: [0.52, 0.02, 0.3], mass: 0.5, color: "#1f77b4"}
  - {name: red_can, shape: cylinder, size: [0.033, 0.12], pose: [0.55, 0.25, 0.0], mass: 0.35, color: "#d62728"}
  - {name: bowl, shape: mesh, mesh: static:meshes/bowl.stl, scale: 1.0, pose: [0.42, -0.14, 0.0], mass: 0.4, pressure: rim, color: "#7f7f7f"}
goal: {object: target, position: [0.35, -0.22], radius: 0.1}
