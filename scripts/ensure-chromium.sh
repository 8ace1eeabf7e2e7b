#!/usr/bin/env bash
# Debian's Chromium (/usr/bin/chromium), which the browser tests drive through
# Playwright; no browser is ever downloaded by Playwright itself.
if [ -x /usr/bin/chromium ]; then
  exit 0
fi
exec bash "$(dirname "$0")/apt-ensure.sh" chromium
