format: rearrangement-scene/1
name: scene_32_5obj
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
  pose: [0.38686422037753254, 0.1587951306511879, 0.42752019089294624]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.03977936999869107, 0.12323406805757058]
  pose: [0.5703315719756421, -0.12910706101252417, -2.716731848669894]
  mass: 0.5297256335394392
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.08025022128586004, 0.09226730807217118, 0.1424149484051701]
  pose: [0.4451596939174864, -0.27574075439426804, 2.2451003553200017]
  mass: 0.36513951685213897
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.10507912570156186, 0.1288338216818759, 0.14732694775348987]
  pose: [0.49178151408033344, 0.03502372718085606, 3.135463498289945]
  mass: 0.2525188857202922
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.03167178405359361, 0.11043357968825739]
  pose: [0.4916001146218764, 0.2591478321799888, 2.60902254789825]
  mass: 0.44877696314579407
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
