# Language-conditioned multi-task table: a red cube, a green cube, a can, a blue and a yellow bowl and a
# distractor at random places. Each episode draws one instruction ("pick up the can", "put the red cube in
# the blue bowl", ...) from its seed; the held-out object-bowl combinations are never collected.
name: ur5_multitask
instruction: "(drawn per episode)"
horizon: 280
control_freq: 20
model_seed: 0
