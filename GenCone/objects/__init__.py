"""FeaturePython proxies (App side only: no GUI imports)."""
