format: rearrangement-scene/1
name: scene_12_6obj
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
  pose: [0.5315205306470767, -0.12435072081760817, -2.8954670716429916]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.07186552880166366, 0.12744339707476982, 0.1675391588436828]
  pose: [0.5988267178447101, -0.007897562018439941, -2.759135641794694]
  mass: 0.5002253341644929
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.058325708586665685, 0.12815664181325323, 0.1926139155857718]
  pose: [0.48059338748977576, 0.25035604705939973, -0.21312915331542026]
  mass: 0.4810757446592841
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.04029211781583383, 0.10954650715221657]
  pose: [0.39769257129549046, -0.3284475878623207, -0.56099435133657]
  mass: 0.7977870580689075
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.03542302173215846, 0.12710931379244342]
  pose: [0.38552508597073454, -0.14037387027643078, -2.3159465931618457]
  mass: 0.6886412344507554
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.09181659976662655, 0.09732371792114435, 0.1607358711897222]
  pose: [0.35472624095765853, -0.03889486427649985, -0.23104374692963514]
  mass: 0.5976379768439075
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
