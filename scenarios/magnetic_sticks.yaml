# Betty's hook: no single stick is long enough, but the two short red magnetic sticks joined end
# to end are.
name: magnetic_sticks
description: Join two magnetic sticks into one long enough to reach the ball.
seed: 31
objects:
  - {name: green_ball, type: ball, color: green, place: groove, at: 0.5}
  - {name: red_stick_a, type: stick, color: red, length: 0.30, magnetic: true, place: table, pose: [-0.25, -0.48, 0.0]}
  - {name: red_stick_b, type: stick, color: red, length: 0.30, magnetic: true, place: table, pose: [0.25, -0.48, 0.0]}
robot:
  pose: [0.0, -0.93, 1.5707963]
goal: {type: grasp, object: green_ball}
