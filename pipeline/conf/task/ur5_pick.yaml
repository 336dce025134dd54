# UR5e + Robotiq 2F-85 lifts a cube placed at a random pose (robosuite Lift).
name: ur5_pick
instruction: pick up the cube
horizon: 150
control_freq: 20
model_seed: 0
