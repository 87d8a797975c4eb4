"""Commands and task panels (GUI only)."""
