#!/usr/bin/env bash
# Installs every Debian package tempo needs when one is missing; a no-op (one dpkg query) when all are there.
# Needs root (or sudo) only when something must be installed.
set -euo pipefail

packages=(
  cmake ninja-build g++ make pkg-config
  libeigen3-dev libcli11-dev nlohmann-json3-dev libhdf5-dev
  libtorch-dev libopenblas0-pthread libblas-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libmujoco-dev libqhull-dev
  python3-numpy python3-matplotlib python3-h5py python3-jsonschema python3-torch
)
# libqhull-dev: Debian 12's mujoco CMake config names /usr/include/libqhull_r, which only it provides.
# Arguments add packages for one target (make fuzz: clang and its libFuzzer runtime).
packages+=("$@")

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "setup: installing ${missing[*]}" >&2
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    echo "setup: these packages are missing and this user cannot install them: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
