format: rearrangement-scene/1
name: scene_26_6obj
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
  pose: [0.5423670853720324, -0.21955787870902876, 0.4714228360887116]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.1191807175417234, 0.09049256281168508, 0.12208858645058152]
  pose: [0.5807921222354454, 0.05219929189213757, 1.0542730352624625]
  mass: 0.625481801746967
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.11684933166053363, 0.07887237446025827, 0.16688464598172603]
  pose: [0.470638671110587, -0.12790886523724954, 2.358902595439507]
  mass: 0.4927471194893594
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.050602004691889316, 0.1527285279603024]
  pose: [0.47114307295078206, 0.0921741083495039, 0.39788252368471166]
  mass: 0.23450403526512273
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.037034127584980064, 0.15938845080884506]
  pose: [0.5091094164124077, 0.19876349361732093, 2.4378976642815715]
  mass: 0.45232342352769306
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: can5
  shape: cylinder
  size: [0.03560777482309018, 0.1814058123245531]
  pose: [0.37703379349318944, 0.06735583198434092, 1.1287257274997708]
  mass: 0.6985560426686768
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
