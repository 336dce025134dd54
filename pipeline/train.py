"""train: behaviour cloning on a LeRobot dataset, with or without the IB term.

policy loss = MSE(action) + beta * I(X;Z), where I(X;Z) is MINE's estimate
between the per-modality tokens X and the fusion output Z. The statistics
network is trained against the policy: one ascent step on the DV bound per
policy step (a real min-max).
"""

from __future__ import annotations

import json
import time

import numpy as np
import torch
import torch.nn.functional as F
from omegaconf import OmegaConf
from tqdm import tqdm

from policies import POLICIES
from policies.mine import MINE

MIN_STD = 1e-3  # dimensions that never change (e.g. a passive joint) must not blow up


def video_backend() -> str:
    """torchcodec (2x faster) needs the system FFmpeg libraries; without them use PyAV quietly."""
    import ctypes.util

    return "torchcodec" if ctypes.util.find_library("avutil") else "pyav"


def load_dataset_tensors(dataset_dir, repo_id: str, cameras: list[str]) -> dict[str, torch.Tensor]:
    """Decode every frame once into memory (uint8 images), instead of decoding video per item."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset(repo_id, root=dataset_dir, return_uint8=True, video_backend=video_backend())
    keys = [f"observation.images.{c}" for c in cameras] + ["observation.state", "action"]
    loader = torch.utils.data.DataLoader(ds, batch_size=128, shuffle=False, num_workers=0)
    parts: dict[str, list[torch.Tensor]] = {k: [] for k in keys}
    for batch in tqdm(loader, desc="decode dataset", unit="batch", leave=False):
        for k in keys:
            parts[k].append(batch[k])
    data = {k: torch.cat(v) for k, v in parts.items()}
    data["stats"] = ds.meta.stats
    return data


def random_shift(imgs: torch.Tensor, pad: int, gen: torch.Generator) -> torch.Tensor:
    """Pad by replication and crop back at a random offset per sample (DrQ/robomimic style)."""
    if pad <= 0:
        return imgs
    b, _, h, w = imgs.shape
    padded = F.pad(imgs.float(), (pad, pad, pad, pad), mode="replicate")
    dx = torch.randint(0, 2 * pad + 1, (b,), generator=gen)
    dy = torch.randint(0, 2 * pad + 1, (b,), generator=gen)
    out = torch.stack([padded[i, :, dy[i]:dy[i] + h, dx[i]:dx[i] + w] for i in range(b)])
    return out.to(imgs.dtype)


def make_spec(cfg, convert_manifest: dict, stats: dict) -> dict:
    def stat(key, name):
        return np.asarray(stats[key][name], dtype=np.float64).reshape(-1)

    return {
        "cameras": list(cfg.convert.cameras),
        "image_size": cfg.convert.image_size,
        "look": cfg.convert.look,
        "state_groups": convert_manifest["state_groups"],
        "action_dim": int(stat("action", "mean").shape[0]),
        "stats": {
            "state_mean": stat("observation.state", "mean").tolist(),
            "state_std": np.maximum(stat("observation.state", "std"), MIN_STD).tolist(),
            "action_mean": stat("action", "mean").tolist(),
            "action_std": np.maximum(stat("action", "std"), MIN_STD).tolist(),
        },
        "task": {"name": cfg.task.name, "instruction": cfg.task.instruction},
    }


def lr_schedule(optimizer, warmup: int, total: int):
    def factor(step: int) -> float:
        if step < warmup:
            return (step + 1) / warmup
        progress = (step - warmup) / max(1, total - warmup)
        return 0.5 * (1.0 + np.cos(np.pi * min(1.0, progress)))

    return torch.optim.lr_scheduler.LambdaLR(optimizer, factor)


def run(cfg, convert_dir, out_dir, manifest: dict) -> None:
    tr, ib = cfg.train, cfg.ib
    if tr.threads > 0:
        torch.set_num_threads(tr.threads)
    torch.manual_seed(tr.seed)
    gen = torch.Generator().manual_seed(tr.seed)
    convert_manifest = json.loads((convert_dir / "manifest.json").read_text())
    data = load_dataset_tensors(convert_dir / "dataset", convert_manifest["repo_id"], list(cfg.convert.cameras))
    spec = make_spec(cfg, convert_manifest, data.pop("stats"))
    n = len(data["action"])

    policy = POLICIES[cfg.policy.name](OmegaConf.to_object(cfg.policy), spec)  # the PolicyConfig dataclass
    policy.train()
    optimizer = torch.optim.AdamW(policy.parameters(), lr=tr.lr, weight_decay=tr.weight_decay)
    scheduler = lr_schedule(optimizer, tr.warmup_steps, tr.steps)
    mine = None
    if ib.name == "mine":
        mine = MINE(policy.x_dim, policy.z_dim, hidden=ib.hidden, layers=ib.layers, lr=ib.lr, ema_alpha=ib.ema_alpha)

    image_keys = [k for k in data if k.startswith("observation.images.")]
    log_path = out_dir / "train_log.jsonl"
    start = time.time()
    bar = tqdm(range(tr.steps), desc=f"train {cfg.policy.name} ib={ib.name}", unit="step")
    with open(log_path, "w") as log:
        for step in bar:
            idx = torch.randint(0, n, (tr.batch_size,), generator=gen)
            batch = {k: v[idx] for k, v in data.items()}
            for k in image_keys:
                batch[k] = random_shift(batch[k], tr.augment_shift, gen)
            out = policy(batch)
            mse = F.mse_loss(out["action"], policy.normalize_action(batch["action"]))
            loss, mi = mse, None
            if mine is not None:
                mine.update(out["x"], out["z"], gen)  # the statistics network's ascent step
                mi = mine.estimate(out["x"], out["z"], gen)  # the policy's descent term
                loss = mse + ib.beta * mi
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            grad_norm = torch.nn.utils.clip_grad_norm_(policy.parameters(), tr.grad_clip)
            optimizer.step()
            scheduler.step()
            if step % tr.log_every == 0 or step == tr.steps - 1:
                row = {"step": step, "loss": loss.item(), "mse": mse.item(), "grad_norm": float(grad_norm),
                       "lr": scheduler.get_last_lr()[0], "mi": None if mi is None else mi.item()}
                log.write(json.dumps(row) + "\n")
                log.flush()
                bar.set_postfix(mse=f"{row['mse']:.4f}", **({} if mi is None else {"I(X;Z)": f"{row['mi']:.3f}"}))
    wall = time.time() - start
    policy.save_pretrained(out_dir / "checkpoint")
    manifest.update(n_frames=n, final_mse=float(mse), final_mi=None if mi is None else float(mi),
                    train_wall_s=round(wall, 2), steps_per_s=round(tr.steps / wall, 3))
