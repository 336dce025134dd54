"""MINE: a neural estimate of I(X;Z) (Belghazi et al., 2018), used as the IB term.

The Donsker-Varadhan bound  I(X;Z) >= E_P[T(x,z)] - log E_{P_X x P_Z}[e^{T(x,z)}]
is maximised over the statistics network T. Samples of the product of the
marginals come from shuffling Z across the batch. The gradient of the log term
is biased on mini-batches; MINE corrects it by dividing by a moving average of
E[e^T] instead of the batch mean (``_EMALogMeanExp``).

The min-max: ``update`` takes one Adam step of T on detached (x, z), raising
the bound; ``estimate`` returns the bound with gradients into x and z (T held
fixed), which the policy adds to its loss scaled by beta.
"""

from __future__ import annotations

import math

import torch
from torch import nn


class StatisticsNetwork(nn.Module):
    """T(x, z): ``layers`` Linear layers with ReLU on concat(x, z) (the paper's released code)."""

    def __init__(self, x_dim: int, z_dim: int, hidden: int = 512, layers: int = 4):
        super().__init__()
        dims = [x_dim + z_dim] + [hidden] * (layers - 1) + [1]
        mods: list[nn.Module] = []
        for i in range(len(dims) - 1):
            mods.append(nn.Linear(dims[i], dims[i + 1]))
            if i < len(dims) - 2:
                mods.append(nn.ReLU())
        self.net = nn.Sequential(*mods)

    def forward(self, x: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([x.flatten(1), z.flatten(1)], dim=1)).squeeze(-1)


class _EMALogMeanExp(torch.autograd.Function):
    """log mean exp(t) forward; backward uses the moving average of mean exp(t) (in log space)."""

    @staticmethod
    def forward(ctx, t: torch.Tensor, running_log: torch.Tensor) -> torch.Tensor:
        ctx.save_for_backward(t, running_log)
        return torch.logsumexp(t, dim=0) - math.log(t.shape[0])

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        t, running_log = ctx.saved_tensors
        return grad * torch.exp(t - running_log) / t.shape[0], None


class MINE(nn.Module):
    def __init__(self, x_dim: int, z_dim: int, hidden: int = 512, layers: int = 4, lr: float = 1e-4,
                 ema_alpha: float = 0.01):
        super().__init__()
        self.T = StatisticsNetwork(x_dim, z_dim, hidden, layers)
        self.ema_alpha = ema_alpha
        self.register_buffer("running_log", torch.tensor(float("nan")))
        self.optimizer = torch.optim.Adam(self.T.parameters(), lr=lr)

    @staticmethod
    def _marginal(z: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        return z[torch.randperm(z.shape[0], generator=generator, device=z.device)]

    def _bound_terms(self, x, z, generator=None):
        t_joint = self.T(x, z)
        t_marg = self.T(x, self._marginal(z, generator))
        return t_joint, t_marg

    def update(self, x: torch.Tensor, z: torch.Tensor, generator: torch.Generator | None = None) -> float:
        """One ascent step of T on the DV bound; returns the bound on this batch (nats)."""
        x, z = x.detach(), z.detach()
        t_joint, t_marg = self._bound_terms(x, z, generator)
        with torch.no_grad():
            batch_log = torch.logsumexp(t_marg, 0) - math.log(t_marg.shape[0])
            if torch.isnan(self.running_log):
                self.running_log.copy_(batch_log)
            else:
                a = self.ema_alpha
                self.running_log.copy_(torch.logaddexp(self.running_log + math.log(1 - a), batch_log + math.log(a)))
        bound = t_joint.mean() - _EMALogMeanExp.apply(t_marg, self.running_log)
        self.optimizer.zero_grad(set_to_none=True)
        (-bound).backward()
        self.optimizer.step()
        return float(t_joint.detach().mean() - batch_log)

    def estimate(self, x: torch.Tensor, z: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        """The DV bound with gradients into x and z only (T's parameters are not trained by it)."""
        for p in self.T.parameters():
            p.requires_grad_(False)
        try:
            t_joint, t_marg = self._bound_terms(x, z, generator)
            return t_joint.mean() - (torch.logsumexp(t_marg, 0) - math.log(t_marg.shape[0]))
        finally:
            for p in self.T.parameters():
                p.requires_grad_(True)
