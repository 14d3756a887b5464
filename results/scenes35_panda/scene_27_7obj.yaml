format: rearrangement-scene/1
name: scene_27_7obj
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
  pose: [0.5010272264809874, 0.18201539538211453, 1.9146284748827522]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.035002518967419086, 0.1914558162517335]
  pose: [0.6284094471205128, -0.16765657066266773, -2.675825972387727]
  mass: 0.6097281870695059
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.05470132606531235, 0.1993298944561953]
  pose: [0.3721888274988908, 0.1215678066145035, -0.905522569223443]
  mass: 0.5619040977889596
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.04793089976288971, 0.14164486423705214]
  pose: [0.34575843314018395, -0.04084365644350213, -0.34654749829153886]
  mass: 0.5888488700877897
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.04712889670801147, 0.14012065020578696]
  pose: [0.48402809169595795, 0.026989966021895406, 0.29760325501396423]
  mass: 0.747040243595601
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.10177949305798223, 0.1357833423587298, 0.1368432124033881]
  pose: [0.4453226852536282, -0.21960138539608087, -1.9860428567248665]
  mass: 0.5840874152762094
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
- name: box6
  shape: box
  size: [0.0797203071662595, 0.10995019448653023, 0.14481920395119924]
  pose: [0.6178241124738619, 0.035439153810406854, -0.24097364508362418]
  mass: 0.4382748182915045
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#8c564b'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
