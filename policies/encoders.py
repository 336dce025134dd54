"""Per-modality encoders: each maps one input to one token of ``token_dim``."""

from __future__ import annotations

import torch
from torch import nn
from torchvision.models import resnet18


def resnet18_trunk(norm: str = "group") -> nn.Sequential:
    """torchvision ResNet-18, random init, cut after layer2 (128 channels, stride 8), as LIBERO does.

    GroupNorm instead of BatchNorm keeps training and single-observation
    inference on the same statistics (as diffusion policy does).
    """
    norm_layer = (lambda c: nn.GroupNorm(c // 16, c)) if norm == "group" else nn.BatchNorm2d
    net = resnet18(weights=None, norm_layer=norm_layer)
    return nn.Sequential(net.conv1, net.bn1, net.relu, net.maxpool, net.layer1, net.layer2)


class SpatialSoftmax(nn.Module):
    """Expected image coordinates of ``num_kp`` learned keypoints (Finn et al.; robomimic)."""

    def __init__(self, channels: int, height: int, width: int, num_kp: int):
        super().__init__()
        self.proj = nn.Conv2d(channels, num_kp, kernel_size=1)
        ys, xs = torch.meshgrid(torch.linspace(-1, 1, height), torch.linspace(-1, 1, width), indexing="ij")
        self.register_buffer("grid", torch.stack([xs.reshape(-1), ys.reshape(-1)], dim=1), persistent=False)

    def forward(self, feats: torch.Tensor) -> torch.Tensor:
        b = feats.shape[0]
        attn = torch.softmax(self.proj(feats).flatten(2), dim=-1)  # (B, K, H*W)
        return (attn @ self.grid).reshape(b, -1)  # (B, K*2)


class ImageEncoder(nn.Module):
    """uint8 or float image (B, 3, H, W) -> token (B, token_dim)."""

    def __init__(self, image_size: int, token_dim: int, num_kp: int, norm: str):
        super().__init__()
        self.trunk = resnet18_trunk(norm)
        side = -(-image_size // 8)  # conv1, maxpool and layer2 each halve the side (rounding up)
        self.keypoints = SpatialSoftmax(128, side, side, num_kp)
        self.out = nn.Linear(num_kp * 2, token_dim)

    def forward(self, img: torch.Tensor) -> torch.Tensor:
        if img.dtype == torch.uint8:
            img = img.float() / 255.0
        return self.out(self.keypoints(self.trunk(img - 0.5)))


class VectorEncoder(nn.Module):
    """A normalised low-dimensional input (joint or gripper state) -> token."""

    def __init__(self, in_dim: int, token_dim: int):
        super().__init__()
        self.net = nn.Linear(in_dim, token_dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)
