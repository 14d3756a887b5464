format: rearrangement-scene/1
name: scene_10_4obj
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
  pose: [0.5541259355611183, -0.1306885947477846, -0.20824392377678347]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.03356668193161442, 0.1483204086164824]
  pose: [0.6156085515292782, 0.21567861617961448, 0.4428861957537471]
  mass: 0.24462503344342085
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.05459239207944737, 0.13599681640893985]
  pose: [0.43240053554030533, -0.30446563023614365, 0.817613778928231]
  mass: 0.48209928206514424
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.046030805881419834, 0.19384441968271068]
  pose: [0.6898656846664597, -0.2870467501814482, -0.5046273882676844]
  mass: 0.35417540672620584
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
