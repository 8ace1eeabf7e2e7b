"""The fixed costs between the socket and the render thread (`run.py`)."""
