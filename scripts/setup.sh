#!/usr/bin/env bash
# Installs libban's build and run dependencies from Debian packages, only what is missing
# (apt-get update runs only when something must be installed). Idempotent. Needs root or sudo.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ccache git
  libtorch-dev              # LibTorch 1.13.1, CPU
  libgloo-dev               # <gloo/...> headers of torch's c10d Gloo backend (data-parallel ban train)
  libopenblas0-openmp       # optimised BLAS; the openmp build shares torch's OpenMP pool
  libeigen3-dev libfmt-dev catch2 libcli11-dev nlohmann-json3-dev
  librsvg2-bin              # rsvg-convert: PNG copies of SVG pictures
  clang-format              # the format check (tests/scripts/test_format.sh)
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module ban and its tests
  blender                   # the ban_blender add-on's headless test (Blender 3.4, system Python 3.11)
)
if [[ "${BAN_SETUP_FUZZ:-0}" == 1 ]]; then packages+=(clang libfuzzer-14-dev); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then missing+=("$p"); fi
done

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# libtorch calls whichever libblas.so.3 is selected: make it OpenBLAS (openmp build).
alt=libblas.so.3-x86_64-linux-gnu
want=/usr/lib/x86_64-linux-gnu/openblas-openmp/libblas.so.3
if [[ -e "$want" ]] && [[ "$(readlink -f /etc/alternatives/$alt 2>/dev/null)" != "$(readlink -f $want)" ]]; then
  echo "setup: selecting OpenBLAS (openmp) as libblas.so.3"
  "${sudo_cmd[@]}" update-alternatives --set "$alt" "$want"
fi
echo "setup: dependencies present"
