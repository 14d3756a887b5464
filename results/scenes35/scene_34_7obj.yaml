format: rearrangement-scene/1
name: scene_34_7obj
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
  pose: [0.44742223159308636, -0.01698676152637263, -0.6129599167510831]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.05323041911468743, 0.13778834382804483]
  pose: [0.34852718301387675, -0.30785512915927243, 2.8402338311740856]
  mass: 0.22316439073627914
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.11696117231292644, 0.1189723665543637, 0.11817440990090121]
  pose: [0.49107747925840983, 0.1683273329803514, -2.9524531908546683]
  mass: 0.546276315165578
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.09606685939844498, 0.11342918333052592, 0.11083670215819841]
  pose: [0.31009424503140687, -0.06697587098030666, 1.338285512455176]
  mass: 0.5875979873878826
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.046781679281461944, 0.14722776215535655]
  pose: [0.5084412138796932, -0.2180038874530224, -0.4470000633337996]
  mass: 0.6587123411638562
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: can5
  shape: cylinder
  size: [0.04342838000710516, 0.18808542865355465]
  pose: [0.5277260386332963, 0.039794669393801996, 0.6534875287397002]
  mass: 0.5369894740992676
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
- name: box6
  shape: box
  size: [0.06727831080874352, 0.07683711734888236, 0.1191655141840499]
  pose: [0.713512259984934, 0.10519863242292737, -1.1470055998929585]
  mass: 0.5123683026333437
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#8c564b'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
