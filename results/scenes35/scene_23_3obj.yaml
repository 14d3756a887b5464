format: rearrangement-scene/1
name: scene_23_3obj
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
  pose: [0.3021213421421941, 0.06403238863594718, 1.7092220174173125]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.07038976991985987, 0.05703122964625941, 0.1663332507385032]
  pose: [0.46894088468009765, -0.20172875063561657, 2.9904450338223523]
  mass: 0.7484852183776971
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.04170040885915259, 0.1720858220968262]
  pose: [0.4390144929184033, 0.1381507962490104, 1.957617976364208]
  mass: 0.7917028978797225
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
