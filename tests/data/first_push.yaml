# A one-push scene for the workbench tests: the target sits just outside the goal, the hand beside it.
format: rearrangement-scene/1
name: first_push
robot:
  model: wam7
  end_effector: hand
  base: [0.0, 0.0, 0.794, 0.0]
  start: [0.586319, 1.675294, -0.624258, 2.001767, -1.467097, 0.836187, 0.378353]
table:
  position: [0.5, 0.0]
  size: [0.6, 0.8]
  height: 0.74
push_height: 0.08
objects:
- name: target
  shape: box
  size: [0.08, 0.08, 0.15]
  pose: [0.42, -0.13, 0.0]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can
  shape: cylinder
  size: [0.035, 0.12]
  pose: [0.66, 0.2, 0.0]
  mass: 0.5
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
