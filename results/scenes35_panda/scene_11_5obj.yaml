format: rearrangement-scene/1
name: scene_11_5obj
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
  pose: [0.4531728788078187, 0.13529397663774256, -2.187581360376188]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.08746174990582828, 0.1398745344525884, 0.12448862854632961]
  pose: [0.5858440972114799, -0.03281941441922315, -0.8906078806862427]
  mass: 0.2813225090342403
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.04810275990678826, 0.16051808717605706]
  pose: [0.4630165963821215, 0.29164771516479204, -2.0488295883590504]
  mass: 0.29526670518399745
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.10206659929480862, 0.1371281477809278, 0.19431976302243023]
  pose: [0.4197333436858685, -0.26625582097607847, 1.638863960858024]
  mass: 0.4055312353523317
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.10870485944966521, 0.12317189147503424, 0.10868670013116685]
  pose: [0.39992979950189067, -0.10998528635909832, -2.2848431172528727]
  mass: 0.6207096703003059
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
