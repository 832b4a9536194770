#!/usr/bin/env bash
# Installs every Debian package mixstress needs. Idempotent: when all are
# present it only checks (dpkg-query) and returns in well under a second.
set -euo pipefail

packages=(
  build-essential clang clang-format cmake ninja-build pkg-config git
  libeigen3-dev libomp-dev
  libhdf5-dev
  libvtk9-dev libosmesa6-dev libglew-dev
  libgtest-dev
  libcli11-dev libtomlplusplus-dev libfmt-dev libspdlog-dev
  python3-h5py python3-numpy hdf5-tools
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

# libvtk9-dev depends on python3-vtk9, which Debian 12's python3-paraview
# conflicts with. ParaView arrives as a recommendation of other packages
# (liggghts, for the LIGGGHTS comparison of docs/performance.md), and then
# apt would only print "unmet dependencies".
if dpkg-query -W -f='${Status}' python3-paraview 2>/dev/null | grep -q "install ok installed"; then
  for p in "${missing[@]}"; do
    if [ "$p" = libvtk9-dev ]; then
      echo "install-deps: libvtk9-dev (VTK 9.1, for render/) cannot be installed next to python3-paraview:" >&2
      echo "  Debian 12's python3-paraview conflicts with python3-vtk9, which libvtk9-dev needs." >&2
      echo "  Remove ParaView ('apt-get remove paraview python3-paraview'; liggghts runs without it," >&2
      echo "  it is only recommended), then run this script again." >&2
      exit 1
    fi
  done
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
