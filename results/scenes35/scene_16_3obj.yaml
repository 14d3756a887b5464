format: rearrangement-scene/1
name: scene_16_3obj
robot:
  model: wam7
  end_effector: hand
  base: [0.0, 0.0, 0.794, 0.0]
  start: [1.372009, 1.603093, -0.294131, 2.153389, -1.253575, 1.050114, 0.450333]
table:
  position: [0.5, 0.0]
  size: [0.6, 0.8]
  height: 0.74
push_height: 0.08
objects:
- name: target
  shape: box
  size: [0.08, 0.08, 0.18]
  pose: [0.4293662235760036, 0.2427943097722255, -0.376467786233198]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.0382114983535314, 0.18107185448481408]
  pose: [0.6975550529365232, 0.21568688523949053, 0.3871331105719156]
  mass: 0.7100537575134962
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.036747155837267814, 0.1330980798088834]
  pose: [0.5712164800826373, 0.023813261541950403, -3.139839484679133]
  mass: 0.502041475304247
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
