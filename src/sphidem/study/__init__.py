"""Studies built from several runs (the paper's §4 comparison)."""
