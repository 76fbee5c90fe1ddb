#!/bin/sh
# Install espeak-ng (the speech synthesiser labkit's speech tests and lab 12 use) when it is missing.
# Debian/Ubuntu: apt-get (as root, or through sudo when available). Safe to run repeatedly.
set -eu
if command -v espeak-ng >/dev/null 2>&1; then
  echo "espeak-ng present: $(espeak-ng --version | head -n 1)"
  exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
  echo "espeak-ng is missing and apt-get is not available: install the espeak-ng package with your system's package manager" >&2
  exit 1
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo -n"; else
    echo "espeak-ng is missing; run as root (or install sudo): apt-get install -y espeak-ng" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends espeak-ng >/dev/null
echo "installed: $(espeak-ng --version | head -n 1)"
