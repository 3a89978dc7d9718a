#!/usr/bin/env bash
# Installs the Debian packages trusmesh needs that are not installed yet
# (checked one by one with dpkg-query; nothing is installed twice). Needs
# root for apt-get (or sudo). Debian 12 (bookworm) package names.
set -euo pipefail

PACKAGES=(
  # toolchain
  g++ cmake make pkg-config
  # libraries (all from Debian, see README "Stack")
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
  nlohmann-json3-dev libcli11-dev libssl-dev
  libvtk9-dev libinsighttoolkit5-dev
  libvtk9-qt-dev qtbase5-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # GUI tests: a real X server with Mesa's software OpenGL
  xvfb xauth libgl1-mesa-dri
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "deps: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

echo "deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "error: not root and no sudo: install as root: apt-get install ${missing[*]}" >&2; exit 2; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
