format: rearrangement-scene/1
name: scene_29_2obj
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
  pose: [0.3463125527974863, 0.012209887828513843, 0.18829384374083213]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.050717879516828525, 0.1175056864118295]
  pose: [0.5601140097425034, 0.03745465375319473, -0.6105332909613725]
  mass: 0.6184836131886837
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
