# The default playbook: <weight> <play name> (plays from the *.ply files in this folder).
# Weights are priors w0; selection among the applicable plays is proportional to the current
# (learned) weights. See smallsize.strategy.playbook for roles, team size and the fill-ins.

# Open play: offense
1.0  Offense Shoot
0.15 Offense Long Shot
1.0  Offense Pass
1.5  Offense One Touch
0.25 Offense Chip Pass
1.0  Build Up
0.25 Own Half Chip
1.0  Corner Cross
1.0  Own Corner Clear
0.3  Clear Upfield
# Open play: defense and loose balls
0.5  Defense Zone
1.0  Defend Own Half
1.0  Midfield Press
1.0  High Press
1.0  Defend Own Corner
0.8  Defend Deep
1.0  Loose Ball
# Restarts
1.0  Our Kickoff Pass
0.3  Our Kickoff Shot
1.0  Their Kickoff
1.0  Free Kick Shot
1.0  Free Kick Pass
0.3  Free Kick Chip
0.3  Free Kick Clear
1.0  Corner Kick One Touch
0.2  Corner Kick Chip Header
1.0  Their Free Kick
1.0  Their Corner Kick
1.0  Our Penalty
1.0  Their Penalty
1.0  Our Ball Placement
1.0  Their Ball Placement
# Stoppages
1.0  Stop
1.0  Halt
1.0  Team Timeout

# Fill-in roles for robots beyond a play's ROLEs (Division A has up to 10 field robots), in
# order; the last repeats. A play's own FILL lines replace this list.
OROLE 8 most_downfield
OROLE 9 most_downfield
FILL mark 8 shot
FILL defend_line {F -0.5 -0.5} {F -0.5 0.5} 0.5 3.0
FILL mark 9 shot
FILL position_for_pass {F rect 0 -0.9 0.6 0.9}
FILL block
