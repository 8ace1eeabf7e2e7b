"""Cost curves: every axis of a scene's work swept over decades, fitted on log-log axes (`run.py`)."""
