"""Case files: schema, loading with ``--set`` overrides, built-in cases, the scene builder."""

from .loader import builtin_names, load_case, to_toml
from .schema import Case

__all__ = ["Case", "builtin_names", "load_case", "to_toml"]
