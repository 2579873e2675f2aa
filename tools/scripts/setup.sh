#!/usr/bin/env bash
# Installs the Debian 12 packages svolod needs (only those missing, without Recommends), then
# configures and builds Release into build/ (with ccache when present).
#   tools/scripts/setup.sh             install what is missing, configure, build
#   tools/scripts/setup.sh --deps-only install what is missing only
# Idempotent, and silent about packages when everything is there.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)

# Build tools, the libraries the built targets link, clang for the fuzz build, gnuplot for the
# benchmark charts (pipeline_examples/lambda_sweep.sh), Slurm and munge for the farm's test
# (tests/farm/test_farm_slurm.sh starts its own daemons, without systemd). openimageio-tools is
# not optional: libopenimageio-dev's CMake config exports its command-line tools as imported
# targets without depending on the package that holds them, and find_package(OpenImageIO) stops
# when they are missing (tools/scripts/check_imported_files.sh keeps this list complete).
packages=(
  cmake g++ ninja-build ccache
  libimath-dev libxxhash-dev libcli11-dev nlohmann-json3-dev
  libembree-dev libosd-dev libopenimageio-dev openimageio-tools libopenexr-dev libopenmesh-dev
  libdraco-dev
  libtinygltf-dev libtbb-dev libmeshoptimizer-dev
  libgtest-dev libbenchmark-dev gnuplot-nox
  clang libclang-rt-14-dev
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=()
  if [ "$(id -u)" -ne 0 ]; then sudo=(sudo); fi
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi
if [ "${1:-}" = "--deps-only" ]; then exit 0; fi

export CCACHE_BASEDIR="$root"  # cache hits across checkouts at different paths
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$root/build"
