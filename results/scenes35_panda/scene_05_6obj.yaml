format: rearrangement-scene/1
name: scene_05_6obj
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
  pose: [0.5691691414640572, -0.06118994704616021, 2.7557261585482813]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.08472776142748223, 0.11821130879979902, 0.18533535893432126]
  pose: [0.342868441863487, -0.08604069204705034, -3.0703695819007173]
  mass: 0.29300229815582446
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.03465026209050718, 0.12857063767741228]
  pose: [0.543653558486319, 0.14020562934969616, 2.477623538602206]
  mass: 0.43629493549253795
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.10628213116384241, 0.09655604638487532, 0.16669510779265123]
  pose: [0.3848793010414401, -0.31162017374089923, -1.4797933805388568]
  mass: 0.580369505291142
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.05779388932721544, 0.13862636626666736, 0.17736655859898764]
  pose: [0.5997137172901372, -0.25688643611155004, 2.793667462645205]
  mass: 0.3627401528907836
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: can5
  shape: cylinder
  size: [0.03643401299252808, 0.13585563551735147]
  pose: [0.3585123584678735, 0.19336334459547055, 3.1020749872816165]
  mass: 0.25617121221195327
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
