#!/usr/bin/env bash
# The farm tests on a live Slurm: installs slurm-wlm and munge from Debian when they are missing
# (setup.sh's list has them), starts a single-node Slurm in a temporary folder without systemd
# (slurm_node.sh), runs test_farm's Slurm suite against it, and stops every daemon it started
# on every exit path.
#   test_farm_slurm.sh TEST_FARM_BINARY
# Exit 77 (ctest's skip) when Slurm is missing and cannot be installed (not root).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
binary=$1

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "test_farm_slurm: Slurm is not installed and this is not root: skipped" >&2
    exit 77
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge \
    >/dev/null
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "test_farm_slurm: slurmd must run as root here (SlurmdUser=root): skipped" >&2
  exit 77
fi

source "$here/slurm_node.sh"
work=$(mktemp -d)
cleanup() {
  slurm_stop
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

if ! slurm_start "$work/slurm"; then
  echo "test_farm_slurm: Slurm did not start; its logs:" >&2
  tail -n 20 "$work"/slurm/log/*.log "$work"/slurm/munge/munged.log >&2 || true
  exit 1
fi
# A suite that skipped (no SLURM_CONF seen) or ran nothing must not pass as a Slurm test.
"$binary" --gtest_filter='*/slurm' | tee "$work/gtest.out"
if grep -q '^\[  SKIPPED \]' "$work/gtest.out" || ! grep -q '^\[  PASSED  \] [1-9]' "$work/gtest.out"; then
  echo "test_farm_slurm: the Slurm suite did not run" >&2
  exit 1
fi
