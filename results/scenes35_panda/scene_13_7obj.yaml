format: rearrangement-scene/1
name: scene_13_7obj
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
  pose: [0.5628680904776061, 0.2754471419350847, -2.436604560339914]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.08256436631617532, 0.08119928981295184, 0.16644022425114907]
  pose: [0.37144880507082056, -0.13521536152893282, 0.021378279394357325]
  mass: 0.42145284472632705
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.055046912782675025, 0.1292336662326471, 0.14245148986946526]
  pose: [0.5284123600619778, 0.023813261541950403, -3.139839484679133]
  mass: 0.29359995971587066
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.03605477196654969, 0.10373352517505106]
  pose: [0.38796079559868657, 0.1887215803441088, 0.6488698483370965]
  mass: 0.3289982194537986
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.03875096903665849, 0.18213929652526997]
  pose: [0.5910819490706278, -0.1900357013116185, -1.1934894629065567]
  mass: 0.7877861132890773
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: can5
  shape: cylinder
  size: [0.0343375480278626, 0.10761027607375627]
  pose: [0.5024997655790021, 0.13869522525361433, -0.7226930703367711]
  mass: 0.6200731133369167
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
- name: can6
  shape: cylinder
  size: [0.0414163130882446, 0.11125889306561598]
  pose: [0.574700710689102, -0.3210065972518832, -1.1861063214044176]
  mass: 0.4497808686949907
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#8c564b'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
