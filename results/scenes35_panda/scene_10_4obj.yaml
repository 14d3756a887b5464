format: rearrangement-scene/1
name: scene_10_4obj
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
  pose: [0.43885872553194016, 0.16707749592408028, -1.2376121020417943]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.06771548927664878, 0.057126300047128285, 0.15697498199414037]
  pose: [0.4734304431322346, -0.1202026337642596, 0.3033526273964706]
  mass: 0.5139891517893467
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.052707220666811855, 0.10229075150856405]
  pose: [0.4174242950974191, -0.007590989419596905, 1.1065649988861503]
  mass: 0.21826105770913062
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.03966494133215821, 0.1708746929908873]
  pose: [0.3409251302802381, 0.31981652484971, -1.4230582730275343]
  mass: 0.7626801976872808
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
