format: rearrangement-scene/1
name: scene_08_2obj
robot:
  model: panda
  end_effector: push_frame
  base: [0.0, 0.0, 0.74, 0.0]
  start: [0.248403, 0.015913, 0.395164, -2.364603, -0.008869, 2.379274, 1.565239]
table:
  position: [0.475, 0.0]
  size: [0.45, 0.8]
  height: 0.74
push_height: 0.12
objects:
- name: target
  shape: box
  size: [0.08, 0.08, 0.18]
  pose: [0.584549958477401, -0.30416675334621907, -0.4216408713992519]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.04409971647943412, 0.19079604340566456]
  pose: [0.36563155504465433, -0.03493082226087524, 2.7697110894808397]
  mass: 0.571992679625775
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
