"""Spatial fusion (BC-MLP): concatenate the tokens and fuse them with an MLP."""

from __future__ import annotations

import torch
from torch import nn

from policies.fusion import register_fusion


@register_fusion("mlp")
class MLPFusion(nn.Module):
    def __init__(self, n_tokens: int, token_dim: int, cfg):
        super().__init__()
        layers: list[nn.Module] = []
        width = n_tokens * token_dim
        for i in range(cfg.fusion_layers):
            layers.append(nn.Linear(width, cfg.fusion_hidden))
            if i < cfg.fusion_layers - 1:
                layers.append(nn.ReLU())
            width = cfg.fusion_hidden
        self.net = nn.Sequential(*layers)
        self.z_dim = cfg.fusion_hidden

    def forward(self, tokens: torch.Tensor) -> torch.Tensor:
        return self.net(tokens.flatten(1))
