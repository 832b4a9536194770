#!/usr/bin/env bash
# Installs every Debian package mixstress needs. Idempotent: when all are
# present it only checks (dpkg-query) and returns in well under a second.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libomp-dev
  libhdf5-dev
  libvtk9-dev libosmesa6-dev libglew-dev
  libgtest-dev
  libcli11-dev libtomlplusplus-dev libfmt-dev libspdlog-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
