format: rearrangement-scene/1
name: scene_16_3obj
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
  pose: [0.5829760844803661, -0.038325774419357805, -3.0586698794023466]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.0306216273135693, 0.16581789281564058]
  pose: [0.31790555850508967, 0.19323363729883247, -0.5338200489516254]
  mass: 0.3517307637685075
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.07040052124102586, 0.09425572063480094, 0.17529771558347165]
  pose: [0.40195171107395455, 0.16751477290996886, 1.5210057314434158]
  mass: 0.3155646446259768
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
