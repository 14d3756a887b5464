format: rearrangement-scene/1
name: scene_24_4obj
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
  pose: [0.3362868704625035, -0.016220237394968973, 0.10235129700578627]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.03073868298714657, 0.18210054156213573]
  pose: [0.496167581120867, 0.1737195734682324, -2.674813197486883]
  mass: 0.7726578374315494
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.10740185501039962, 0.06569472701626196, 0.12256315352080344]
  pose: [0.7057216830604376, 0.22732512116140702, 0.8906819339565413]
  mass: 0.6177256077301734
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.05473899139466758, 0.10797382728058191]
  pose: [0.37428443191480487, -0.11308692749163712, -2.218875169594548]
  mass: 0.2917439191416507
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
