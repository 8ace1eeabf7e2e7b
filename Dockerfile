# shaded: one container, N worker processes, each with its own headless GL context.
#   docker build -t shaded .                               # or, with podman: scripts/container.sh build
#   docker run -p 8000:8000 shaded                         # CPU: Mesa llvmpipe
#   docker run --gpus all -p 8000:8000 shaded              # NVIDIA GPU (NVIDIA container toolkit)
# docs/deploy.md has the rest: a read-only root filesystem, the GPU path, Kubernetes.
#
# The base is debian:bookworm-slim with Debian's own python3 (3.11), not python:3.11-slim-bookworm:
# Python, Mesa and every C library under them then come from one archive with one stream of
# security updates, and where no registry can be reached the base is made exactly from that
# archive (scripts/container.sh base, with mmdebstrap), so the image the tests build and run is
# the image anyone builds. The official Python image would put a second, source-built Python
# beside Debian's, and could only be imitated here.

# ---- Debian's python3, the interpreter of the builder and of the image alike
FROM debian:bookworm-slim AS python
ENV LANG=C.UTF-8 \
    PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1
COPY scripts/apt-ensure.sh /usr/local/lib/shaded/apt-ensure.sh
RUN bash /usr/local/lib/shaded/apt-ensure.sh python3 \
    && apt-get clean && rm -rf /var/lib/apt/lists/*

# ---- the dependency lists, read from pyproject.toml (their one source); copied on by content,
# so that an edit elsewhere in pyproject.toml does not reinstall the dependencies
FROM python AS requirements
COPY pyproject.toml /tmp/pyproject.toml
RUN python3 -c "import tomllib; p = tomllib.load(open('/tmp/pyproject.toml', 'rb')); \
open('/tmp/runtime.txt', 'w').write('\n'.join(p['project']['dependencies']) + '\n'); \
open('/tmp/build.txt', 'w').write('\n'.join(p['build-system']['requires']) + '\n')"

# ---- the wheel, and the environment it is installed into
FROM python AS builder
ENV PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1
RUN bash /usr/local/lib/shaded/apt-ensure.sh python3-venv \
    && apt-get clean && rm -rf /var/lib/apt/lists/*
COPY --from=requirements /tmp/runtime.txt /tmp/build.txt /requirements/
# /opt/build: the build backend. /opt/shaded: what the image runs, dependencies first (this
# layer is kept while the dependency list stays the same).
RUN python3 -m venv /opt/build && /opt/build/bin/pip install --quiet -r /requirements/build.txt \
    && python3 -m venv /opt/shaded && /opt/shaded/bin/pip install --quiet -r /requirements/runtime.txt
WORKDIR /src
COPY pyproject.toml README.md ./
COPY app app
COPY renderer renderer
COPY shaders shaders
COPY static static
# The wheel, built from the tree and installed (not editable): the image holds no source tree.
# pip leaves the environment last, so the image carries no installer; numpy's own test suite
# (17 MB) goes too.
RUN /opt/build/bin/pip wheel --quiet --no-deps --no-build-isolation --wheel-dir /wheels . \
    && /opt/shaded/bin/pip install --quiet --no-deps --no-index /wheels/shaded-*.whl \
    && /opt/shaded/bin/pip check \
    && /opt/shaded/bin/pip uninstall --quiet --yes pip setuptools \
    && find /opt/shaded/lib/python3*/site-packages/numpy -depth -type d -name tests -exec rm -rf {} +

# ---- the image
FROM python AS runtime
# The same EGL and Mesa (llvmpipe) list as `make run` and `make test` (scripts/ensure-egl.sh).
# The user: uid and gid 10001; its home is the cache directory, the one place outside /tmp that
# it writes. That directory is open to all like /tmp (sticky), so that it stays writable under
# an arbitrary uid and under a mount that takes its mode but not its owner (podman's --tmpfs).
COPY scripts/ensure-egl.sh /usr/local/lib/shaded/ensure-egl.sh
RUN bash /usr/local/lib/shaded/ensure-egl.sh \
    && apt-get clean && rm -rf /var/lib/apt/lists/* \
    && groupadd --gid 10001 shaded \
    && useradd --uid 10001 --gid 10001 --no-create-home --home-dir /var/cache/shaded \
               --shell /usr/sbin/nologin shaded \
    && install -d -o 10001 -g 10001 -m 1777 /var/cache/shaded
COPY --from=builder /opt/shaded /opt/shaded

# The NVIDIA container toolkit mounts the driver's EGL and GL libraries (and their glvnd vendor
# files) only when "graphics" is among the capabilities; libegl1 and libgl1 are the glvnd
# dispatchers that find them. Without a GPU, glvnd falls back to Mesa. shaded uses no CUDA, so
# no "compute"; "utility" brings nvidia-smi.
# Mesa keeps compiled shaders in MESA_SHADER_CACHE_DIR (bounded in bytes): a later start, or a
# second worker, skips the compile. Writable paths are that directory and /tmp (where
# `shaded serve` makes the workers' shared metrics directory); the root filesystem may be
# read-only (docs/deploy.md).
ENV PATH=/opt/shaded/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    XDG_CACHE_HOME=/var/cache/shaded \
    MESA_SHADER_CACHE_DIR=/var/cache/shaded/mesa \
    MESA_SHADER_CACHE_MAX_SIZE=64M \
    NVIDIA_VISIBLE_DEVICES=all \
    NVIDIA_DRIVER_CAPABILITIES=graphics,utility \
    SHADED_HOST=0.0.0.0 \
    SHADED_PORT=8000 \
    SHADED_WORKERS=2
VOLUME ["/var/cache/shaded"]
USER 10001:10001
EXPOSE 8000
# Ready, not merely alive: /readyz renders a 1×1 scene, at the port the service is configured with.
HEALTHCHECK --interval=30s --timeout=12s --start-period=60s --retries=3 \
    CMD ["python3", "-c", "import os, urllib.request; urllib.request.urlopen(f\"http://127.0.0.1:{os.environ['SHADED_PORT']}/readyz\", timeout=11)"]
CMD ["shaded", "serve"]
