#!/usr/bin/env bash
# What scripts/container.sh needs to build and run the image on a Debian host without Docker:
# rootful podman with runc (crun refuses hybrid cgroup hosts), the CNI bridge and iptables for
# published ports, and mmdebstrap to make the base image where no registry can be reached.
exec bash "$(dirname "$0")/apt-ensure.sh" podman runc containernetworking-plugins iptables mmdebstrap catatonit
