# UR5e + Robotiq 2F-85 picks a cube and puts it in a bowl; both placed at random on the table.
name: ur5_put
instruction: put the cube in the bowl
horizon: 260
control_freq: 20
model_seed: 0
