#!/usr/bin/env bash
# shaded's container image, built and run with rootful podman on a Debian host that has no
# Docker daemon and may reach no container registry.
#
#   scripts/container.sh base            the base image the Dockerfile names: kept if present, else
#                                        pulled, else made here from Debian's archive (mmdebstrap)
#   scripts/container.sh build [ARG...]  base, then `podman build` of this tree (layer cache kept),
#                                        tagged localhost/shaded:latest and localhost/shaded:VERSION
#   scripts/container.sh podman ARG...   podman with this project's storage and settings, e.g.
#                                        scripts/container.sh podman run --rm -p 127.0.0.1:8000:8000 localhost/shaded
#
# Images and the layer cache live in $SHADED_PODMAN_DIR (default /var/tmp/shaded-podman), outside
# the checkout and apart from the system's /var/lib/containers, so that they survive between runs
# of the tests on one machine; a fresh machine makes them on the first run. The tools come from
# scripts/ensure-podman.sh (`make container-tools`).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
STORE=${SHADED_PODMAN_DIR:-/var/tmp/shaded-podman}
STATE=${SHADED_PODMAN_RUN:-/run/shaded-podman}   # per boot: podman's runroot and tmp_dir
IMAGE=${SHADED_IMAGE:-localhost/shaded}
BASE=docker.io/library/debian:bookworm-slim       # what the Dockerfile's FROM debian:bookworm-slim names
CACHE_TAG=localhost/shaded-build-cache:latest     # keeps the builder stage's layers from being pruned

die() { echo "container.sh: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || die "run as root: the image is built and run with rootful podman"
command -v podman >/dev/null || die "podman is not installed: run 'make container-tools'"

configure() {
  mkdir -p "$STORE" "$STATE"
  # Limits podman may set: root here may lack CAP_SYS_RESOURCE, so podman's default of 1048576
  # open files and processes fails in setrlimit; the host's own hard limits always succeed.
  local nofile nproc pid_max
  nofile=$(ulimit -Hn); nproc=$(ulimit -Hu); pid_max=$(cat /proc/sys/kernel/pid_max)
  [ "$nofile" = unlimited ] && nofile=1048576
  if [ "$nproc" = unlimited ] || [ "$nproc" -gt "$pid_max" ]; then nproc=$pid_max; fi
  # runc: crun refuses hosts with a hybrid cgroup v1/v2 layout. cgroupfs and a file events log:
  # the host may run no systemd.
  cat > "$STORE/containers.conf.tmp" <<EOF
[containers]
default_ulimits = ["nofile=$nofile:$nofile", "nproc=$nproc:$nproc"]

[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
events_logger = "file"
tmp_dir = "$STATE/libpod"
EOF
  cat > "$STORE/storage.conf.tmp" <<EOF
[storage]
driver = "overlay"
graphroot = "$STORE/storage"
runroot = "$STATE/storage"
EOF
  mv "$STORE/containers.conf.tmp" "$STORE/containers.conf"
  mv "$STORE/storage.conf.tmp" "$STORE/storage.conf"
  export CONTAINERS_CONF="$STORE/containers.conf" CONTAINERS_STORAGE_CONF="$STORE/storage.conf"
}

# "deb URI SUITE COMPONENTS" for each Debian suite this host's apt knows (its mirror, its security
# archive), so the base comes from the same archive as the host's own packages.
debian_sources() {
  local arch; arch=$(dpkg --print-architecture)
  apt-get indextargets --format '$(REPO_URI) $(RELEASE) $(COMPONENT)' \
      'Identifier: Packages' 'Origin: Debian' "Architecture: $arch" |
    awk '{ key = $1 " " $2
           if (!(key in comps)) { order[++n] = key; comps[key] = $3 }
           else if (index(" " comps[key] " ", " " $3 " ") == 0) comps[key] = comps[key] " " $3 }
         END { for (i = 1; i <= n; i++) print "deb " order[i] " " comps[order[i]] }'
}

# debian:bookworm-slim as Debian publishes it: the minbase variant, merged /usr, documentation,
# manuals and translations left out by dpkg for every later install too, downloaded packages
# deleted after each apt run. No Python, no CA bundle: the Dockerfile installs what it uses.
make_base() {
  local codename sources=() tar="$STORE/base.tar"
  codename=$(. /etc/os-release && echo "$VERSION_CODENAME")
  [ "$codename" = bookworm ] || die "the base is made from this host's Debian archive, which is $codename, not bookworm"
  mapfile -t sources < <(debian_sources)
  if [ ${#sources[@]} -eq 0 ]; then apt-get update -qq; mapfile -t sources < <(debian_sources); fi
  [ ${#sources[@]} -gt 0 ] || die "this host's apt knows no Debian archive to make the base image from"
  printf 'making %s from:\n' "$BASE"; printf '  %s\n' "${sources[@]}"
  local clean='"rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"'
  rm -f "$tar"
  mmdebstrap --variant=minbase --format=tar --quiet \
    --hook-dir=/usr/share/mmdebstrap/hooks/merged-usr \
    --dpkgopt='path-exclude=/usr/share/doc/*' --dpkgopt='path-include=/usr/share/doc/*/copyright' \
    --dpkgopt='path-exclude=/usr/share/man/*' --dpkgopt='path-exclude=/usr/share/groff/*' \
    --dpkgopt='path-exclude=/usr/share/info/*' --dpkgopt='path-exclude=/usr/share/lintian/*' \
    --dpkgopt='path-exclude=/usr/share/locale/*' \
    --aptopt="DPkg::Post-Invoke { $clean; }" --aptopt="APT::Update::Post-Invoke { $clean; }" \
    --aptopt='Dir::Cache::pkgcache ""' --aptopt='Dir::Cache::srcpkgcache ""' \
    --aptopt='Acquire::Languages "none"' --aptopt='Acquire::GzipIndexes "true"' \
    --customize-hook='rm -rf "$1"/var/lib/apt/lists/* "$1"/var/cache/apt/*.bin "$1"/var/log/*.log' \
    "$codename" "$tar" "${sources[@]}"
  podman import --quiet --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
    --change 'CMD ["bash"]' "$tar" "$BASE" >/dev/null
  rm -f "$tar"
}

base() {
  podman image exists "$BASE" && return 0
  if podman pull --quiet "$BASE" >/dev/null 2>"$STORE/pull.err"; then
    echo "pulled $BASE"; return 0
  fi
  echo "no registry answered for $BASE ($(tail -1 "$STORE/pull.err" | cut -c1-160)); making it locally"
  local t0=$SECONDS
  make_base
  echo "made $BASE in $((SECONDS - t0)) s"
}

build() {
  base
  local version home
  version=$(python3 -c 'import sys, tomllib; print(tomllib.load(open(sys.argv[1], "rb"))["project"]["version"])' \
            "$ROOT/pyproject.toml")
  # pip in the builder must trust the CAs the host trusts (a proxy's CA may be among them): the
  # host's bundle reaches pip through a throwaway /root, mounted for the RUN steps only, so none
  # of it is in any layer.
  home=$(mktemp -d "$STORE/buildhome.XXXXXX")
  trap 'rm -rf "$home"' RETURN
  local bundle=${PIP_CERT:-/etc/ssl/certs/ca-certificates.crt}
  if [ -r "$bundle" ]; then
    mkdir -p "$home/.config/pip"
    cp "$bundle" "$home/.config/pip/ca-bundle.crt"
    printf '[global]\ncert = /root/.config/pip/ca-bundle.crt\n' > "$home/.config/pip/pip.conf"
  fi
  # --format docker: the OCI format has no HEALTHCHECK, and podman would drop it.
  local common=(--pull=never --format docker --layers -v "$home:/root" -f "$ROOT/Dockerfile")
  podman build "${common[@]}" -t "$IMAGE:latest" -t "$IMAGE:$version" "$@" "$ROOT"
  # The builder stage is no parent of the final image: tagged, its layers survive the prune
  # below, which drops only what earlier builds left untagged.
  podman build "${common[@]}" --quiet --target builder -t "$CACHE_TAG" "$@" "$ROOT" >/dev/null
  podman image prune --force >/dev/null
}

configure
cmd=${1:-}; [ $# -gt 0 ] && shift
case "$cmd" in
  base) base ;;
  build) build "$@" ;;
  podman) exec podman "$@" ;;
  *) sed -n '2,17p' "$0" >&2; exit 2 ;;
esac
