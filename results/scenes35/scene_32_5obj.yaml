format: rearrangement-scene/1
name: scene_32_5obj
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
  pose: [0.6685644022489954, 0.16745745274751578, -2.7399635111511964]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.10934858446122883, 0.1366715354482237, 0.16409253491395678]
  pose: [0.5126304151069918, 0.04982396986281723, 2.3698234488837704]
  mass: 0.3270576790689178
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.06053561302867757, 0.051985802610529215, 0.1986775997325501]
  pose: [0.6243872599543974, 0.091054337647898, -0.6873677789737851]
  mass: 0.3879621630756268
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.07758765641336807, 0.05802739894287542, 0.1779236072559556]
  pose: [0.6942133510214263, -0.30882699173091643, -2.3875064157601407]
  mass: 0.7888064855277197
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.07309337806897769, 0.12185200976366414, 0.1458576025008286]
  pose: [0.6081918980243937, -0.13784138233133741, -0.18775916489899291]
  mass: 0.45508995688295667
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
