# Section 17.4.5, case 2: trap near 150, ball near 135. The default value field already pushes
# left, away from the trap: no exploration is needed.
name: trap_case_2
description: Ball at 135/300, trap at 150/300.
seed: 12
traps:
  - {at: 0.55}
objects:
  - {name: green_ball, type: ball, color: green, place: groove, at: 0.45}
  - {name: blue_stick, type: stick, color: blue, length: 0.70, place: table, pose: [0.0, -0.45, 0.0]}
robot:
  pose: [0.0, -0.93, 1.5707963]
goal: {type: grasp, object: green_ball}
