format: rearrangement-scene/1
name: scene_30_3obj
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
  pose: [0.5348795191199676, -0.004467785387778089, -2.11358079148851]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.037202683709914704, 0.19503501764098322]
  pose: [0.31396903328223397, 0.012870702403984136, 2.976063712546858]
  mass: 0.47548941321342947
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.05877469663126502, 0.09907664934574968, 0.11317738028523237]
  pose: [0.7007042626915996, 0.08618432251465713, -0.8788555446075907]
  mass: 0.2533448833852356
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
