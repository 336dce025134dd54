"""BC policies as compositions of parts: encoders, a fusion module, a head and an optional IB term."""

from policies.configuration_bc import IBConfig, PolicyConfig
from policies.fusion import FUSIONS
from policies.modeling_bc import BCPolicy

# Policy names -> the policy class that builds them from a PolicyConfig.
POLICIES = {"bc_mlp": BCPolicy}

__all__ = ["BCPolicy", "FUSIONS", "IBConfig", "POLICIES", "PolicyConfig"]
