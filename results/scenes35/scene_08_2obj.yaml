format: rearrangement-scene/1
name: scene_08_2obj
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
  pose: [0.47520315672006114, 0.15188570181099226, -0.6019624968798354]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.033929324097247825, 0.1608005205513219]
  pose: [0.5964652819618294, 0.11424567007292707, -1.6882891708920849]
  mass: 0.3738947956265982
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
