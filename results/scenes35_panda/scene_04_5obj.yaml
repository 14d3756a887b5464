format: rearrangement-scene/1
name: scene_04_5obj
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
  pose: [0.4771548917990282, -0.09382981853194944, -1.5022923168475029]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.10117129273239034, 0.13284761237960052, 0.1714989064827957]
  pose: [0.5381337151539132, 0.06314631697383655, -1.488672751755534]
  mass: 0.6596506542660552
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.051467555505629474, 0.18988785986663043]
  pose: [0.36620326364389166, -0.3043187092675568, 0.8350886954037473]
  mass: 0.6186583459293673
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.04952750395507964, 0.18297289824317134]
  pose: [0.5603493670583205, -0.1989677751202847, -0.007569396319871746]
  mass: 0.6545027497652609
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.03158753761412298, 0.181930413388384]
  pose: [0.3144862029445414, 0.2581152703121864, -3.032822456187336]
  mass: 0.631034722047396
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
