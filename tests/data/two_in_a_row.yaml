# Two boxes in a row: the target pushes the box in front of it on its way to the goal (plan files in
# tests/data/plans_history in which several objects move at once).
format: rearrangement-scene/1
name: two_in_a_row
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
- name: box
  shape: box
  size: [0.08, 0.08, 0.12]
  pose: [0.3399, -0.13, 0.0]
  mass: 0.5
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.24, -0.13]
  radius: 0.1
