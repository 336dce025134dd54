"""Fusion modules: tokens (B, M, D) -> latent Z (B, z_dim). One file per module.

A module registers itself with ``@register_fusion("name")`` and takes
``(n_tokens, token_dim, cfg)``; it exposes ``z_dim``.
"""

from __future__ import annotations

FUSIONS: dict[str, type] = {}


def register_fusion(name: str):
    def wrap(cls):
        FUSIONS[name] = cls
        return cls

    return wrap


from policies.fusion import mlp  # noqa: E402,F401  (registers)
