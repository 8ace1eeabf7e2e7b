#!/usr/bin/env bash
# The EGL and Mesa (llvmpipe) libraries that moderngl's headless context needs; moderngl's EGL
# backend also loads libGL.so.1 (libgl1), which none of the EGL packages pulls in.
exec bash "$(dirname "$0")/apt-ensure.sh" libegl1 libegl-mesa0 libgl1-mesa-dri libgl1
