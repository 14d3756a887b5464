format: rearrangement-scene/1
name: scene_19_6obj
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
  pose: [0.4215801250381667, 0.04987990312410895, 1.4910274089106297]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.05586781008081197, 0.0591299464793358, 0.14887443540113418]
  pose: [0.5347453499622802, 0.23327889870584773, 0.9149911531049115]
  mass: 0.22194619542045466
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.11289551194497831, 0.07164922222899142, 0.14777041756918244]
  pose: [0.44196054718107125, -0.13251935797412057, 1.786813088425263]
  mass: 0.21728315246532443
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.1086968851413942, 0.13889144822030425, 0.1751312516606437]
  pose: [0.5551341620718961, -0.180727927089597, -3.084351052417861]
  mass: 0.7327164062605167
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.08010468390172751, 0.08784692015258787, 0.15897558919732147]
  pose: [0.5611973609806438, -0.0011347445158412794, 2.0942376595451098]
  mass: 0.27641305454388554
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.08374697304063491, 0.13933991433687365, 0.10258921061124576]
  pose: [0.5026195187737578, 0.15235710385891377, -1.8376083134097492]
  mass: 0.4691694658721237
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
