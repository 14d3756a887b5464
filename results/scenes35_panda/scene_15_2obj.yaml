format: rearrangement-scene/1
name: scene_15_2obj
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
  pose: [0.48922255782173535, 0.2297941125939582, -1.6830630116363257]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.10839381362428455, 0.0704258326843497, 0.11299823093877354]
  pose: [0.38692213685920507, -0.12036412382533673, -1.1234791526109449]
  mass: 0.6164132228910386
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
