#!/usr/bin/env bash
# The EGL and Mesa (llvmpipe) libraries that moderngl's headless context needs.
exec bash "$(dirname "$0")/apt-ensure.sh" libegl1 libegl-mesa0 libgl1-mesa-dri
