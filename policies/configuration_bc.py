"""Config dataclasses of the BC policies and the IB term (Hydra groups ``policy`` and ``ib``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class PolicyConfig:
    """A BC policy is a composition: per-modality encoders -> fusion -> head.

    Defaults follow LIBERO's BC-MLP (the paper's appendix) at CPU size; the
    ``preset=paper`` group restores the paper's head width.
    """

    name: str = "bc_mlp"
    fusion: str = "mlp"  # a key of policies.fusion.FUSIONS
    token_dim: int = 64  # every modality is encoded to one token of this size
    keypoints: int = 32  # spatial-softmax keypoints per camera
    norm: str = "group"  # normalisation in the ResNet trunk: group | batch
    fusion_hidden: int = 256
    fusion_layers: int = 4
    head_hidden: int = 256
    head_layers: int = 2


@dataclass
class IBConfig:
    """The Information Bottleneck term: policy loss = MSE + beta * I(X;Z) estimate."""

    name: str = "none"  # none | mine
    beta: float = 0.0  # > 0 compresses I(X;Z), < 0 raises it (paper, eq. 6)
    hidden: int = 512  # statistics network T(x, z): `layers` Linear layers of this width
    layers: int = 4
    lr: float = 1e-4  # its own Adam; the released code uses 1e-5 over far longer runs
    ema_alpha: float = 0.01  # moving average of E[e^T] for the bias-corrected gradient
