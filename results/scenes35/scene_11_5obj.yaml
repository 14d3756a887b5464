format: rearrangement-scene/1
name: scene_11_5obj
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
  pose: [0.3086571460939899, 0.02813428463803741, 3.132833505989195]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.03757569790824243, 0.15025250119585937]
  pose: [0.3469317712779777, -0.2915699879543463, 2.957720328804874]
  mass: 0.6330953054717614
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.08475584670945872, 0.08147720370152081, 0.15482800701500624]
  pose: [0.6344662377629182, 0.08414469740845637, -2.14396204979729]
  mass: 0.782192879179487
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.03757429734493893, 0.14659368728766164]
  pose: [0.40823342253639733, 0.1950468490835271, 2.9410995461757317]
  mass: 0.2593417543399186
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.039301349727634396, 0.1490511263225504]
  pose: [0.7031845095685589, 0.2504168131114154, -2.595791187269568]
  mass: 0.6056691736551252
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
