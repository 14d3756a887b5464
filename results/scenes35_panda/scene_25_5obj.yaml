format: rearrangement-scene/1
name: scene_25_5obj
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
  pose: [0.5986132880148444, 0.16407375984175687, -0.38135031785429385]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.09460624334508842, 0.05957112760411526, 0.17831002160285545]
  pose: [0.3820059472120747, 0.15188556387718344, 2.079173065697706]
  mass: 0.40036966825746717
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.07913961128922317, 0.11416952791179605, 0.13292306472642168]
  pose: [0.4719959957481733, 0.23511904781366022, -2.603549223731488]
  mass: 0.5834850867842045
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.08150691067015067, 0.09439170923639831, 0.15211616495976854]
  pose: [0.3354077713717602, -0.10427321428008601, -0.10705763771612276]
  mass: 0.5084412138796932
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.08002004112506249, 0.09915890579499445, 0.15497433367422525]
  pose: [0.4205861220121658, 0.029579183335505466, -2.975363673483209]
  mass: 0.5624034622686982
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
