"""shaded's HTTP service (FastAPI). It never touches GL: renders go to the render thread."""
