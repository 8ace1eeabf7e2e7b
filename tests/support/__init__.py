"""Helpers the tests share: exact shading, reference scenes, server processes, the playground page."""
