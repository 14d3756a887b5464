format: rearrangement-scene/1
name: scene_09_3obj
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
  pose: [0.5963192216010331, 0.05639002182509889, 3.0108259386826086]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.030812835070204637, 0.14332955300388064]
  pose: [0.3756906889161747, -0.04587647679895479, 1.4823287682384905]
  mass: 0.3649573675541784
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.03841598141413173, 0.14668569501620732]
  pose: [0.42356479070861025, -0.3148009513894314, -2.4208611766669352]
  mass: 0.6156085515292782
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
