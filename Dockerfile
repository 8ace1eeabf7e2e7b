# shaded: one container, N worker processes, each with its own headless GL context.
#   docker build -t shaded .
#   docker run -p 8000:8000 shaded                         # CPU: Mesa llvmpipe
#   docker run --gpus all -p 8000:8000 shaded              # NVIDIA GPU (NVIDIA container toolkit)
FROM python:3.11-slim-bookworm

# The NVIDIA container toolkit mounts the driver's EGL library (and its glvnd
# vendor file) only when "graphics" is among the capabilities; libegl1 is the
# glvnd dispatcher that finds it. Without a GPU, glvnd falls back to Mesa.
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    NVIDIA_VISIBLE_DEVICES=all \
    NVIDIA_DRIVER_CAPABILITIES=graphics,compute,utility \
    SHADED_HOST=0.0.0.0 \
    SHADED_PORT=8000 \
    SHADED_WORKERS=2

WORKDIR /srv/shaded

# The same EGL step as `make run` and `make test`.
COPY scripts/ensure-egl.sh scripts/ensure-egl.sh
RUN bash scripts/ensure-egl.sh && rm -rf /var/lib/apt/lists/*

# The same Python install as `make run`: pyproject.toml is the one list of dependencies.
COPY pyproject.toml README.md ./
COPY app app
COPY renderer renderer
COPY shaders shaders
RUN pip install --no-cache-dir -e . \
    && useradd --system --uid 10001 --home-dir /srv/shaded --shell /usr/sbin/nologin shaded

USER 10001
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=30s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=4).status != 200)"]
CMD ["shaded", "serve"]
