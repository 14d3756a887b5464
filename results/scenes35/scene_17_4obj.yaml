format: rearrangement-scene/1
name: scene_17_4obj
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
  pose: [0.6032450293776745, 0.26584965657977433, -1.9505471421205614]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.10151313828010952, 0.10429437594075237, 0.17579598868236176]
  pose: [0.6763825104889041, 0.14657087082838005, -1.6998058149709963]
  mass: 0.3574732240162861
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.059607685651098516, 0.07390787557607499, 0.12520356525700554]
  pose: [0.5584525006768498, 0.14736631131740696, -0.12625157049739988]
  mass: 0.7308474441598067
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.04504250047579511, 0.19992788451786025]
  pose: [0.5114441231674893, 0.048888472140448225, 1.0893097518618404]
  mass: 0.6896307075272652
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
