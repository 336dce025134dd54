"""BC policy: per-modality encoders -> X (the tokens) -> fusion -> Z -> head -> action.

X and Z are what the IB term measures (paper, section 4.2): X is the
concatenation of the per-modality features before fusion, Z the fusion output.
The policy normalises its own inputs and outputs with the dataset statistics
it was trained on, so a checkpoint drives the robot without the dataset.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch
from safetensors.torch import load_file, save_file
from torch import nn

from policies.configuration_bc import PolicyConfig
from policies.encoders import ImageEncoder, VectorEncoder
from policies.fusion import FUSIONS


def mlp(in_dim: int, hidden: int, layers: int, out_dim: int) -> nn.Sequential:
    mods: list[nn.Module] = []
    for _ in range(layers):
        mods += [nn.Linear(in_dim, hidden), nn.ReLU()]
        in_dim = hidden
    mods.append(nn.Linear(in_dim, out_dim))
    return nn.Sequential(*mods)


class BCPolicy(nn.Module):
    """``spec`` describes the data: cameras, image_size, state groups (name -> [start, stop)),
    action_dim, and the normalisation stats (state/action mean and std)."""

    def __init__(self, cfg: PolicyConfig, spec: dict):
        super().__init__()
        self.cfg, self.spec = cfg, spec
        d = cfg.token_dim
        self.cameras = list(spec["cameras"])
        self.state_groups = {k: tuple(v) for k, v in spec["state_groups"].items()}
        self.image_encoders = nn.ModuleDict(
            {cam: ImageEncoder(spec["image_size"], d, cfg.keypoints, cfg.norm) for cam in self.cameras}
        )
        self.state_encoders = nn.ModuleDict({k: VectorEncoder(b - a, d) for k, (a, b) in self.state_groups.items()})
        n_tokens = len(self.image_encoders) + len(self.state_encoders)
        self.fusion = FUSIONS[cfg.fusion](n_tokens, d, cfg)
        self.head = mlp(self.fusion.z_dim, cfg.head_hidden, cfg.head_layers, spec["action_dim"])
        self.x_dim, self.z_dim = n_tokens * d, self.fusion.z_dim
        stats = spec["stats"]
        for name in ("state_mean", "state_std", "action_mean", "action_std"):
            self.register_buffer(name, torch.tensor(stats[name], dtype=torch.float32))

    # -- training ---------------------------------------------------------
    def normalize_action(self, action: torch.Tensor) -> torch.Tensor:
        return (action - self.action_mean) / self.action_std

    def forward(self, batch: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """Returns x (B, x_dim), z (B, z_dim) and the normalised action prediction."""
        state = (batch["observation.state"] - self.state_mean) / self.state_std
        tokens = [self.image_encoders[c](batch[f"observation.images.{c}"]) for c in self.cameras]
        tokens += [self.state_encoders[k](state[:, a:b]) for k, (a, b) in self.state_groups.items()]
        tokens = torch.stack(tokens, dim=1)  # (B, M, D)
        z = self.fusion(tokens)
        return {"x": tokens.flatten(1), "z": z, "action": self.head(z)}

    # -- inference (the shape of lerobot's policies) -----------------------
    def reset(self) -> None:
        """Clear per-episode state. BC-MLP keeps none; temporal policies keep their history here."""

    @torch.no_grad()
    def select_action(self, observation: dict) -> np.ndarray:
        """One observation (HxWx3 uint8 images, state vector) -> one unnormalised action."""
        batch = {"observation.state": torch.as_tensor(np.asarray(observation["observation.state"]),
                                                      dtype=torch.float32)[None]}
        for cam in self.cameras:
            img = torch.as_tensor(np.asarray(observation[f"observation.images.{cam}"]))
            batch[f"observation.images.{cam}"] = img.permute(2, 0, 1)[None] if img.shape[-1] == 3 else img[None]
        was_training = self.training
        self.eval()
        action = self(batch)["action"][0] * self.action_std + self.action_mean
        self.train(was_training)
        return action.numpy()

    # -- checkpoints --------------------------------------------------------
    def save_pretrained(self, directory: str | Path) -> None:
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        save_file({k: v.contiguous() for k, v in self.state_dict().items()}, directory / "model.safetensors")
        (directory / "config.json").write_text(json.dumps({"policy": asdict(self.cfg), "spec": self.spec}, indent=2))
        (directory / "normalization.json").write_text(json.dumps(self.spec["stats"], indent=2))

    @classmethod
    def from_pretrained(cls, directory: str | Path) -> "BCPolicy":
        directory = Path(directory)
        meta = json.loads((directory / "config.json").read_text())
        policy = cls(PolicyConfig(**meta["policy"]), meta["spec"])
        policy.load_state_dict(load_file(directory / "model.safetensors"))
        policy.eval()
        return policy
