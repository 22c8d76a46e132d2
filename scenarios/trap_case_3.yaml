# Section 17.4.5, case 3: trap near 60-65, ball near 150: push right and walk round the table.
name: trap_case_3
description: Ball at 150/300, trap at 62/300.
seed: 13
traps:
  - {at: 0.207}
objects:
  - {name: green_ball, type: ball, color: green, place: groove, at: 0.5}
  - {name: blue_stick, type: stick, color: blue, length: 0.70, place: table, pose: [0.0, -0.45, 0.0]}
robot:
  pose: [0.0, -0.93, 1.5707963]
goal: {type: grasp, object: green_ball}
