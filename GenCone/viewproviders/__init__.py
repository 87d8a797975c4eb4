"""GUI side of GenCone's objects."""
