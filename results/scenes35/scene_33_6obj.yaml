format: rearrangement-scene/1
name: scene_33_6obj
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
  pose: [0.4394630969165714, 0.15390190701888906, -0.0026522516085045744]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.04003376499868831, 0.1184742693991604]
  pose: [0.6595068531373659, -0.19812842884670268, -1.5566419995768828]
  mass: 0.3806644921103141
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.036115292938582164, 0.1499749117462021]
  pose: [0.4890134840818022, -0.12845453340150526, -0.16027582906367588]
  mass: 0.664007414956019
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.03862057239230353, 0.19405211334896982]
  pose: [0.7299449595645384, 0.14504844964571462, -2.8882275758626017]
  mass: 0.3590909793405631
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.05055289869573537, 0.10504698714914563]
  pose: [0.48145586184326294, 0.019020594985511785, -0.47053475141223444]
  mass: 0.6887469412320368
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.11746145028106993, 0.1294996949183347, 0.13231969638411248]
  pose: [0.6500065320310224, 0.27932497049389826, -0.18611445066646892]
  mass: 0.6699632107046087
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
