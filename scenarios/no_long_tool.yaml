# No tool combination is long enough: one short, non-magnetic stick for a ball mid-groove.
name: no_long_tool
description: The only stick is too short to reach the ball.
seed: 51
objects:
  - {name: green_ball, type: ball, color: green, place: groove, at: 0.5}
  - {name: short_stick, type: stick, color: blue, length: 0.25, place: table, pose: [0.0, -0.48, 0.0]}
robot:
  pose: [0.0, -0.93, 1.5707963]
goal: {type: grasp, object: green_ball}
