format: rearrangement-scene/1
name: scene_17_4obj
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
  pose: [0.4977126107467375, 0.20568266657086987, 0.9782965539683435]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.09633804917991817, 0.07379499123235232, 0.13969394432486126]
  pose: [0.4129607770729077, 0.02936998842599403, -0.11956095234773745]
  mass: 0.20341004956934347
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.1185757171114063, 0.13960673811582192, 0.1059659412856751]
  pose: [0.5644490708183317, 0.01977741270579847, -0.7799243767542561]
  mass: 0.6435970016152006
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.054207315694915756, 0.18898353840118817]
  pose: [0.6061646949381752, 0.2757496021048276, -2.097782510861689]
  mass: 0.46293672591528745
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
