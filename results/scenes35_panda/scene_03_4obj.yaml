format: rearrangement-scene/1
name: scene_03_4obj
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
  pose: [0.4352807886896837, 0.009630354848643496, 1.401887605723224]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.0799509036425266, 0.13195183568653004, 0.17455590370316543]
  pose: [0.41421240801728054, 0.13175842444085506, 1.942264959552321]
  mass: 0.7133972121752996
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.11675356691449221, 0.072776668430065, 0.10256527875152036]
  pose: [0.5453355952594461, -0.09331330152283518, 3.1127658476012536]
  mass: 0.5975243987810948
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.08249302335160862, 0.0962745720430082, 0.10767789706726272]
  pose: [0.5779497635218886, 0.12308506127516528, -2.1881314730248325]
  mass: 0.5853051236638054
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
