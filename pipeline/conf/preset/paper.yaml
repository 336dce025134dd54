# @package _global_
# The paper's sizes (LIBERO, appendix tables): for a GPU machine, not the 2-core default.
convert:
  image_size: 128
policy:
  head_hidden: 1024
  head_layers: 2
ib:
  lr: 1.0e-5
train:
  lr: 1.0e-4
  steps: 50000
  batch_size: 64
eval:
  n_episodes: 50
collect:
  n_episodes: 50
