format: rearrangement-scene/1
name: scene_25_5obj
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
  pose: [0.6478319951375091, 0.27784216317185373, -1.6407635024428338]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.07015914060881824, 0.06576636714016246, 0.15689322458065708]
  pose: [0.6276348729026955, 0.12733366224019815, 2.7823716957460842]
  mass: 0.7687054325726905
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.03685225227845009, 0.10091102837770079]
  pose: [0.6440113940125739, -0.03655000483304888, 1.1224750746741643]
  mass: 0.7850209222050075
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.048682635686584506, 0.16915496910680974]
  pose: [0.3641288683613086, -0.16795821577693584, -1.9238742085766496]
  mass: 0.49914894161311907
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.031890809160722663, 0.17099219517381498]
  pose: [0.4641842451181705, -0.08307240993231496, 0.22795407135983448]
  mass: 0.6248794776826412
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
