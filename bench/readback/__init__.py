"""Readback of a rendered frame, each way moderngl and GL allow (`run.py`)."""
