format: rearrangement-scene/1
name: scene_31_4obj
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
  pose: [0.44099281930854045, 0.06365819816002027, 1.1444253084947302]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.11041575447429178, 0.12019209115096421, 0.18815064700340708]
  pose: [0.591728379191177, 0.27128266217225006, -1.7009178701209269]
  mass: 0.6159833272944124
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.042021791823573615, 0.15112496279059306]
  pose: [0.37380079833907515, 0.18351859132119264, -2.2760727067619806]
  mass: 0.5873714207434848
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.03664131724206852, 0.15187107106586245]
  pose: [0.4767172555486028, 0.25262778531097985, -1.6996819067543814]
  mass: 0.479692600363775
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
