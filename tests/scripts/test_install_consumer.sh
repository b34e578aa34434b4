#!/usr/bin/env bash
# Installs the build into a temporary prefix and checks the installed layout (headers, the ban
# command and its module, both libraries, config, ban.pc); the installed `ban` links no LibTorch.
# Then builds and runs two consumer projects against it through find_package(ban):
#   tests/consumer_core  ban::core only, with find_package(Torch) disabled and Torch_DIR
#                        pointing nowhere; its run loads the network backend on demand
#   tests/consumer       ban::ban with COMPONENTS torch (the torch-level API)
set -euo pipefail
: "${BAN_SOURCE_DIR:?}" "${BAN_BINARY_DIR:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$BAN_BINARY_DIR" --prefix "$work/prefix" >/dev/null
for f in include/ban/ban.hpp include/ban/error.hpp include/ban/recover/backend.hpp bin/ban \
         lib/ban/ban-torch-commands.so lib/cmake/ban/banConfig.cmake lib/cmake/ban/banCoreTargets.cmake \
         lib/cmake/ban/banTorchTargets.cmake lib/cmake/ban/banConfigVersion.cmake lib/pkgconfig/ban.pc \
         share/ban/models/ban-cmu31.pt; do
  [[ -e "$work/prefix/$f" ]] || { echo "missing from install: $f"; exit 1; }
done
ls "$work/prefix"/lib/libban_core.so.0* "$work/prefix"/lib/libban_torch.so.0* >/dev/null || { echo "no versioned libraries"; exit 1; }
if ldd "$work/prefix/bin/ban" | grep -E "libtorch|libc10"; then echo "the installed ban links LibTorch"; exit 1; fi
if ldd "$work/prefix/lib/libban_core.so.0" | grep -E "libtorch|libc10"; then echo "libban_core links LibTorch"; exit 1; fi
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --modversion ban | grep -qx "0.1.0"
"$work/prefix/bin/ban" --version | grep -q "0.1.0"
"$work/prefix/bin/ban" doctor | grep -q "^libban 0.1.0"   # the torch command module, installed

cmake -S "$BAN_SOURCE_DIR/tests/consumer_core" -B "$work/core" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_DISABLE_FIND_PACKAGE_Torch=ON -DTorch_DIR="$work/nowhere" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/core" >/dev/null
out=$("$work/core/core_consumer")
echo "$out"
[[ "$out" == *"ban filled 15 samples; backend $work/prefix/lib/libban_torch.so.0"* ]]

cmake -S "$BAN_SOURCE_DIR/tests/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" >/dev/null
out=$("$work/build/consumer")
echo "$out"
[[ "$out" == *"31 frames at 30 fps"* ]]
