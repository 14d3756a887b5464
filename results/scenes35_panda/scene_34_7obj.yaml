format: rearrangement-scene/1
name: scene_34_7obj
robot:
  model: panda
  end_effector: push_frame
  base: [0.0, 0.0, 0.74, 0.0]
  start: [0.248403, 0.015913, 0.395164, -2.364603, -0.008869, 2.379274, 1.565239]
table:
  position: [0.475, 0.0]
  size: [0.45, 0.8]
  height: 0.74
push_height: 0.12
objects:
- name: target
  shape: box
  size: [0.08, 0.08, 0.18]
  pose: [0.4066242177313265, 0.16293496634212157, -1.1668199365750842]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.07394553154933634, 0.12292615003504995, 0.15903213463448446]
  pose: [0.597374432374224, -0.10909194053788823, -1.117115373526949]
  mass: 0.3875841348316008
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.034624698314523514, 0.1612696844641432]
  pose: [0.4867471920647684, 0.03323217370677484, 3.1150476040490407]
  mass: 0.28931913533353626
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.09745650215679427, 0.13086543140319862, 0.17217303627135155]
  pose: [0.49324837407573485, -0.23295575722011785, 1.3768826266234626]
  mass: 0.553907016575508
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.03232364940213475, 0.16925016802573128]
  pose: [0.3412818575806046, -0.2147923144579795, -0.37695835528867905]
  mass: 0.24354004387221523
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: can5
  shape: cylinder
  size: [0.03160270474665336, 0.1988683901479494]
  pose: [0.5835016376315009, -0.3055511328621938, 2.9447381037894687]
  mass: 0.5595406828340261
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
- name: box6
  shape: box
  size: [0.11860623100096927, 0.1317887170037804, 0.12514605171157991]
  pose: [0.4095934810586729, -0.0730164842573181, -2.5220324250815547]
  mass: 0.7361941457741294
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#8c564b'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
