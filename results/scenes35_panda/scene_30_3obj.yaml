format: rearrangement-scene/1
name: scene_30_3obj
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
  pose: [0.6128425845534308, -0.21530570125611537, -1.4386520901492064]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.09646718278148364, 0.06705662851483138, 0.18992979102862448]
  pose: [0.6107717989581538, 0.23236498955563334, 1.763665942981147]
  mass: 0.3688876992873872
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.0904242966535401, 0.10467522194598153, 0.1778879542573625]
  pose: [0.5163525579604784, 0.07824633839179729, 1.7502724702289179]
  mass: 0.5444116655247027
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
