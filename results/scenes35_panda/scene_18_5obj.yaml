format: rearrangement-scene/1
name: scene_18_5obj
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
  pose: [0.5641995794568124, -0.20317282675665815, -0.4770306368297539]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.050391044909802465, 0.1165937638499868]
  pose: [0.5784088597155441, 0.16544030257869735, 2.682695492128831]
  mass: 0.6691822297335246
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.1183320216800308, 0.084476851281592, 0.14157766731276913]
  pose: [0.3946070088485645, -0.31402959283110343, 2.925595354057082]
  mass: 0.46438359577693983
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.06757270036372547, 0.05382089976956259, 0.11446817574671025]
  pose: [0.47367786397552475, 0.17753956133188575, 0.2482665395293946]
  mass: 0.26837154712602274
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.08141475927363423, 0.11502423215018687, 0.14208308118095564]
  pose: [0.3776303354864619, 0.12703055415906017, -1.0692355244959986]
  mass: 0.21394664953136341
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
