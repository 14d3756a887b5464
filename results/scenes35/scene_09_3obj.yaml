format: rearrangement-scene/1
name: scene_09_3obj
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
  pose: [0.37386940065594987, 0.04257496213255746, 2.178635788373544]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.06156771856533468, 0.058276284705469285, 0.15816192865013817]
  pose: [0.6503719657747145, -0.24877750982456126, -2.3452738484860203]
  mass: 0.4588507824134894
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.08835594900618149, 0.0952272515682367, 0.1845236576329019]
  pose: [0.4405114328771701, -0.08305096158835851, 2.8205929048549994]
  mass: 0.538393195506419
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
