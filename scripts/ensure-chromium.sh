#!/usr/bin/env bash
# Makes sure Debian's Chromium (/usr/bin/chromium), which the browser tests drive
# through Playwright, is installed; installs it with apt-get where it is missing.
# No browser is ever downloaded by Playwright itself.
set -euo pipefail
if [ -x /usr/bin/chromium ]; then
  exit 0
fi
echo "installing chromium for the browser tests"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo_cmd=(sudo); else
    echo "error: /usr/bin/chromium missing and not root (no sudo): apt-get install chromium" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends chromium
