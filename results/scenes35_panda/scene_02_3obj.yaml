format: rearrangement-scene/1
name: scene_02_3obj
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
  pose: [0.46555034036179666, 0.262463901192142, -0.7895828003630778]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.0399861473370118, 0.1022733811240552]
  pose: [0.574544512669303, 0.27768190518765834, 2.9337798055552193]
  mass: 0.5702648515922296
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.0439611380229255, 0.1913360992466736]
  pose: [0.5262530763528429, -0.28261996722613514, 1.5163422953548498]
  mass: 0.5268791524666387
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
