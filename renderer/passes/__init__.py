"""Render passes: each draws one thing into one target."""
