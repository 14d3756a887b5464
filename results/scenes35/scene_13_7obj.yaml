format: rearrangement-scene/1
name: scene_13_7obj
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
  pose: [0.35315760301683397, 0.11489831809394613, 0.28973119119824364]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.03542302173215846, 0.12710931379244342]
  pose: [0.6852119996818178, -0.15906651382980527, -1.102493799041004]
  mass: 0.6886412344507554
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.09181659976662655, 0.09732371792114435, 0.1607358711897222]
  pose: [0.5118112041429668, 0.14203080595953677, -2.8724516745345707]
  mass: 0.5976379768439075
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.038614039974449746, 0.10391721029882028]
  pose: [0.3433769764150486, -0.21382001607527368, -0.30547954968356006]
  mass: 0.6651022904596136
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.054260894676314175, 0.06508021407018555, 0.12107210937357343]
  pose: [0.4779369473634055, -0.2790794887421621, -0.2186219682268411]
  mass: 0.44621076395814563
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: can5
  shape: cylinder
  size: [0.03781347606443826, 0.1648917234574876]
  pose: [0.695093154969912, 0.19830863759492068, -2.841088541084173]
  mass: 0.5074578499863678
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
- name: can6
  shape: cylinder
  size: [0.04165198604332151, 0.1328205713989979]
  pose: [0.316479026645953, -0.32629124507543295, 2.0144596939793127]
  mass: 0.25366430910325954
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#8c564b'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
