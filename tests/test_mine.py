"""MINE recovers the known mutual information of correlated Gaussians."""

import math

import torch

from policies.mine import MINE


def test_mine_estimates_correlated_gaussians_within_20_percent():
    torch.manual_seed(0)
    d, rho = 4, 0.8
    true_mi = -d / 2 * math.log(1 - rho**2)  # 2.04 nats
    gen = torch.Generator().manual_seed(0)

    def sample(n):
        x = torch.randn(n, d, generator=gen)
        return x, rho * x + math.sqrt(1 - rho**2) * torch.randn(n, d, generator=gen)

    mine = MINE(d, d, hidden=128, layers=4, lr=1e-3)
    for _ in range(600):
        mine.update(*sample(512), generator=gen)
    with torch.no_grad():
        estimate = sum(float(mine.estimate(*sample(4096), generator=gen)) for _ in range(4)) / 4
    assert abs(estimate - true_mi) / true_mi < 0.2, estimate


def test_mine_sees_no_information_in_independent_samples():
    torch.manual_seed(1)
    gen = torch.Generator().manual_seed(1)
    mine = MINE(4, 4, hidden=128, layers=4, lr=1e-3)
    for _ in range(300):
        mine.update(torch.randn(512, 4, generator=gen), torch.randn(512, 4, generator=gen), generator=gen)
    with torch.no_grad():
        estimate = float(mine.estimate(torch.randn(4096, 4, generator=gen), torch.randn(4096, 4, generator=gen)))
    assert abs(estimate) < 0.1, estimate
