# Low clutter for the Universal Robots UR5 (the extra 'arms'): the WAM's low_clutter.yaml laid out on the UR5's workspace
# (static/robots/ur5/robot.yaml), nothing between the target and the goal.
format: rearrangement-scene/1
name: ur5_low_clutter
robot: {model: ur5}
table: {position: [0.475, 0.0], size: [0.45, 0.8], height: 0.74}
push_height: 0.12
objects:
  - {name: target, shape: box, size: [0.08, 0.08, 0.18], pose: [0.565, 0.22, 0.0], mass: 0.3, color: "#2ca02c"}
  - {name: can, shape: cylinder, size: [0.033, 0.12], pose: [0.64, -0.25, 0.0], mass: 0.35, color: "#d62728"}
goal: {object: target, position: [0.35, -0.22], radius: 0.1}
