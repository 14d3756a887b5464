format: rearrangement-scene/1
name: scene_20_7obj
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
  pose: [0.6378784796207255, 0.16544030257869735, 2.682695492128831]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.05797668049803598, 0.0795397211219581, 0.1448782275337632]
  pose: [0.2683842103307952, -0.3147787993491615, -0.13429743711465836]
  mass: 0.6334948810012457
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.0516271091119924, 0.06521501380840214, 0.14538128328824942]
  pose: [0.3928093451314194, -0.31402959283110343, 2.925595354057082]
  mass: 0.38588458721820956
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.03390123156197485, 0.17687041144688326]
  pose: [0.49823715196736645, 0.17753956133188575, 0.2482665395293946]
  mass: 0.30606278544487714
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.07244403675602377, 0.1128399158913625, 0.12460339665541774]
  pose: [0.37017378064861595, 0.12703055415906017, -1.0692355244959986]
  mass: 0.454446929685362
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: can5
  shape: cylinder
  size: [0.04593952864009265, 0.19809662381377946]
  pose: [0.3275864355633453, -0.0559464696945427, -0.4993791799815819]
  mass: 0.3586831044584917
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
- name: box6
  shape: box
  size: [0.06577993817269859, 0.08788246439775678, 0.1961445281596047]
  pose: [0.5538535351839289, -0.2981159272748193, -0.21194678751475093]
  mass: 0.22624654847251457
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#8c564b'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
