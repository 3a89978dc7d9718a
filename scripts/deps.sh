#!/usr/bin/env bash
# Installs the Debian packages trusmesh needs that are not installed yet
# (checked one by one with dpkg-query; nothing is installed twice). Needs
# root for apt-get (or sudo). Debian 12 (bookworm) package names.
set -euo pipefail

PACKAGES=(
  # toolchain
  g++ cmake make ninja-build pkg-config
  # libraries (all from Debian, see README "Stack")
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
  nlohmann-json3-dev libcli11-dev libssl-dev
  libvtk9-dev libinsighttoolkit5-dev
  libvtk9-qt-dev qtbase5-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # `trusmesh study` draws study.png with gnuplot (pngcairo)
  gnuplot-nox
  # GUI tests: a real X server with Mesa's software OpenGL
  xvfb xauth libgl1-mesa-dri
  # the Python module (python/, docs/python.md) and its tests
  pybind11-dev python3-dev python3-numpy python3-pytest
)
# `deps.sh checks`: also what scripts/fuzz.sh and scripts/sanitize.sh need:
# Clang and its runtimes for the fuzzers (libFuzzer, ASan, UBSan:
# libclang-rt-14-dev is only a Recommends of clang, and apt runs with
# --no-install-recommends here), and llvm-symbolizer (package llvm) for
# readable reports. The sanitizer build uses GCC, whose runtimes (libasan8,
# libubsan1) come with g++.
CHECK_PACKAGES=(clang libclang-rt-14-dev llvm)
for list in "$@"; do
  case "$list" in
    checks) PACKAGES+=("${CHECK_PACKAGES[@]}") ;;
    *) echo "error: deps.sh: unknown package list '$list' (known: checks)" >&2; exit 2 ;;
  esac
done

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
