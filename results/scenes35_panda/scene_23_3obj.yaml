format: rearrangement-scene/1
name: scene_23_3obj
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
  pose: [0.5875048990232667, 0.27932497049389826, -0.18611445066646892]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.052375514436088705, 0.10759230381964865, 0.19629660689714673]
  pose: [0.5948618327718184, -0.2546047207927904, 0.4846044391979518]
  mass: 0.5589511182164459
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.030025888939125618, 0.10575096677835383]
  pose: [0.425148253196335, 0.12647839312508535, 1.2865997102853255]
  mass: 0.24858437800756308
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
