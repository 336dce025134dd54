# BC-MLP (spatial fusion): camera, joint and gripper tokens, concatenated, fused by a 4-layer MLP.
name: bc_mlp
fusion: mlp
token_dim: 64
keypoints: 32
norm: group
fusion_hidden: 256
fusion_layers: 4
head_hidden: 256
head_layers: 2
