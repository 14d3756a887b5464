format: rearrangement-scene/1
name: scene_02_3obj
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
  pose: [0.6052984483746287, 0.04675641673361597, 2.597223714428168]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.05818144925695527, 0.1114144540933685, 0.19779306074023592]
  pose: [0.5268791524666387, 0.26853085395287335, 2.9625327583441]
  mass: 0.48235036488832744
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.08786142994670984, 0.10495939446195038, 0.17486932715271253]
  pose: [0.4192122194277356, -0.01679939491236143, 2.061386659544377]
  mass: 0.5196383457680849
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
