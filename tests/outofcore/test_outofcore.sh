#!/usr/bin/env bash
# Out of core: a render whose SVO files add up to more than its memory limit completes, with the
# same image as without the limit, because the files are mapped and their pages come and go.
# As root on a machine with cgroups (v2 memory.max, or v1 memory.limit_in_bytes) it creates a
# memory cgroup, copies the files and renders inside it, and removes the cgroup on every exit
# path. Without them it says so and checks only the prediction (a render refused at once).
#   test_outofcore.sh SVOLOD WRITE_SPHERE_SVO WORK_DIR
set -euo pipefail
svolod=$1 writer=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
limit_mib=256
view=(--width 160 --height 120 --spp 4 --camera 0,0,3.2,0,0,0,0,1,0,40)

# expect_refused NAME PATTERN COMMAND...: the command exits 2 with PATTERN in its one error line.
expect_refused() {
  local name=$1 pattern=$2
  shift 2
  set +e
  "$@" 2>"$work/$name.err"
  local rc=$?
  set -e
  if [ "$rc" -ne 2 ] || ! grep -q "$pattern" "$work/$name.err"; then
    echo "outofcore: $name: not refused (exit $rc):" >&2
    cat "$work/$name.err" >&2
    exit 1
  fi
  echo "outofcore: $name refused as predicted: $(cat "$work/$name.err")"
}

# The prediction, with or without cgroups: a city whose triangles do not fit 64 MiB is refused
# with exit 2 before anything is tessellated.
"$svolod" example-city "$work/city" --blocks-x 1 --blocks-z 1 >/dev/null
expect_refused over_budget 'this render needs about' \
  "$svolod" render "$work/city/city.json" -o "$work/refused.exr" --lambda 0 --memory-budget 64M

cgroup=
cleanup() {
  if [ -n "$cgroup" ] && [ -d "$cgroup" ]; then rmdir "$cgroup" 2>/dev/null || true; fi
  rm -rf "$work/copies"
}
trap cleanup EXIT

version=
if [ "$(id -u)" -eq 0 ]; then
  if [ -f /sys/fs/cgroup/cgroup.controllers ] && grep -qw memory /sys/fs/cgroup/cgroup.controllers; then
    version=2
    parent=/sys/fs/cgroup$(awk -F: '$1 == "0" { print $3 }' /proc/self/cgroup)
  elif [ -d /sys/fs/cgroup/memory ]; then
    version=1
    parent=/sys/fs/cgroup/memory$(awk -F: '$2 == "memory" { print $3 }' /proc/self/cgroup)
  fi
fi
if [ -z "$version" ]; then
  echo "outofcore: no memory cgroup this process can create (not root, or no cgroups):" \
    "checked the prediction only"
  exit 0
fi
cgroup="$parent/svolod_outofcore_$$"
if ! mkdir "$cgroup" 2>/dev/null; then
  cgroup=
  echo "outofcore: cannot create a memory cgroup under $parent: checked the prediction only"
  exit 0
fi
if [ "$version" = 2 ]; then
  echo $((limit_mib << 20)) >"$cgroup/memory.max"
  echo 0 >"$cgroup/memory.swap.max" 2>/dev/null || true
else
  echo $((limit_mib << 20)) >"$cgroup/memory.limit_in_bytes"
fi

# Inside the cgroup, the limit is what a render is checked against: the city at lambda 0 needs
# more than 256 MiB and is refused, naming the cgroup's limit.
expect_refused in_cgroup "the cgroup's limit allows" \
  sh -c "echo \$\$ >'$cgroup/cgroup.procs' && exec '$svolod' render '$work/city/city.json' \
    -o '$work/refused_in_cgroup.exr' --lambda 0"

# SVO files: copies of one sphere at vres 512, overlapping, so that every ray traverses them all.
"$writer" "$work/sphere.svo" --vres 512 >/dev/null
size=$(stat -c %s "$work/sphere.svo")
copies=$(((limit_mib << 20) * 3 / 2 / size + 1))
mkdir -p "$work/copies"
for i in $(seq 1 "$copies"); do cp "$work/sphere.svo" "$work/copies/$i.svo"; done
"$svolod" render "$work"/copies/*.svo -o "$work/free.exr" "${view[@]}" >/dev/null
# Inside the cgroup, the copies are made again, so that their pages are charged to it, and then
# rendered.
rm -rf "$work/copies"
sh -c "echo \$\$ >'$cgroup/cgroup.procs' && mkdir -p '$work/copies' &&
  for i in \$(seq 1 $copies); do cp '$work/sphere.svo' '$work/copies/'\$i.svo; done &&
  exec '$svolod' render '$work'/copies/*.svo -o '$work/limited.exr' ${view[*]} \
    --stats-json '$work/limited.json'" >/dev/null
if [ "$version" = 2 ]; then
  peak=$(cat "$cgroup/memory.peak" 2>/dev/null || echo 0)
else
  peak=$(cat "$cgroup/memory.max_usage_in_bytes")
fi
total=$((copies * size))
"$svolod" compare "$work/limited.exr" "$work/free.exr" --json >"$work/compare.json"
if ! grep -q '"max_abs":0.0,' "$work/compare.json"; then
  echo "outofcore: the image under the limit differs: $(cat "$work/compare.json")" >&2
  exit 1
fi
if [ "$total" -le $((limit_mib << 20)) ] || [ "$peak" -gt $((limit_mib << 20)) ]; then
  echo "outofcore: files $total bytes, cgroup peak $peak, limit $((limit_mib << 20))" >&2
  exit 1
fi
echo "outofcore: cgroup v$version limit $limit_mib MiB; $copies SVO files of $((size >> 20)) MiB" \
  "($((total >> 20)) MiB in all) rendered with a cgroup peak of $((peak >> 20)) MiB; the image" \
  "is identical"
