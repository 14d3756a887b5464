format: rearrangement-scene/1
name: scene_22_2obj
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
  pose: [0.46109189638244713, 0.019020594985511785, -0.47053475141223444]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.06765769118000209, 0.09335202261227032, 0.13394318332481187]
  pose: [0.509894881977564, -0.14419282231273212, -2.59655263283207]
  mass: 0.48469478572781866
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
