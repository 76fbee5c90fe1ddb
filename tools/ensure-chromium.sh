#!/usr/bin/env bash
# Make sure a headless-capable Chromium is installed for labkit's browser test
# (tests/test_viz_browser.py). Idempotent: does nothing when one is on PATH.
# Debian/Raspberry Pi OS: apt's `chromium`; Ubuntu: `chromium-browser` as a fallback.
# Called from .ci/run; needs root (or sudo) only when it has to install.
set -euo pipefail

for exe in chromium chromium-browser google-chrome google-chrome-stable; do
  if command -v "$exe" >/dev/null 2>&1; then
    echo "ensure-chromium: found $(command -v "$exe")"
    exit 0
  fi
done

if ! command -v apt-get >/dev/null 2>&1; then
  echo "ensure-chromium: no Chromium and no apt-get; install Chromium by hand (or set LABKIT_CHROMIUM)" >&2
  exit 1
fi

SUDO=""
if [ "$(id -u)" != 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "ensure-chromium: not root and no sudo; run: apt-get install -y chromium" >&2
    exit 1
  fi
fi

echo "ensure-chromium: installing chromium with apt-get..."
$SUDO apt-get update -qq
if ! DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium >/dev/null; then
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium-browser >/dev/null
fi
command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1
echo "ensure-chromium: installed $(command -v chromium || command -v chromium-browser)"
