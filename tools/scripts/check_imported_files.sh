#!/usr/bin/env bash
# Checks that setup.sh's package list installs every file the build's CMake packages reference.
#   tools/scripts/check_imported_files.sh BUILD_DIR
#
# A package's CMake config may export imported targets whose files live in a package it does not
# depend on (Debian 12's libopenimageio-dev exports /usr/bin/iconvert, which is in
# openimageio-tools). find_package then fails on a fresh machine, while any machine that once
# installed that package hides the fault. So for each package config and find module the
# configured BUILD_DIR uses (its CMakeCache's *_DIR, *_LIBRARY and *_INCLUDE_DIR entries), every
# file its imported targets check for and every include directory they export must belong to a
# Debian package that setup.sh's list pulls in through Depends and Pre-Depends alone (what
# --no-install-recommends installs). Exits 1 naming each file, its package and the config.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:?usage: check_imported_files.sh BUILD_DIR}
cache="$build/CMakeCache.txt"
[ -f "$cache" ] || { echo "check_imported_files: $cache: not configured" >&2; exit 2; }

# Include directories the build removes from imported targets itself (cmake/FindOpenImageIOFixed).
stripped_include_dirs='^/usr/include/opencv4$'

# setup.sh's list, read from its packages=( ... ) block.
read -r -a listed <<<"$(sed -n '/^packages=(/,/^)/p' "$root/tools/scripts/setup.sh" |
  sed -e '1d' -e '$d' -e 's/#.*//' | tr '\n' ' ')"

# The Depends/Pre-Depends closure of that list over the installed packages. An alternative
# (a | b) is satisfied by whichever is installed; a virtual name by the installed packages that
# provide it.
closure=$(dpkg-query -W -f='${db:Status-Abbrev}\t${Package}\t${Depends}, ${Pre-Depends}\t${Provides}\n' |
  awk -F'\t' -v roots="${listed[*]}" '
    function bare(d) { sub(/^[ \t]+/, "", d); sub(/[ \t(:].*$/, "", d); return d }
    $1 ~ /^ii/ {
      installed[$2] = 1; deps[$2] = $3
      n = split($4, p, ","); for (i = 1; i <= n; ++i) if (bare(p[i]) != "") providers[bare(p[i])] = providers[bare(p[i])] " " $2
    }
    END {
      n = split(roots, queue, " "); head = 1
      for (i = 1; i <= n; ++i) seen[queue[i]] = 1
      while (head <= n) {
        pkg = queue[head++]
        if (!(pkg in installed)) continue
        print pkg
        m = split(deps[pkg], clauses, ",")
        for (c = 1; c <= m; ++c) {
          k = split(clauses[c], alternatives, "|")
          for (a = 1; a <= k; ++a) {
            name = bare(alternatives[a]); if (name == "") continue
            candidates = (name in installed) ? name : providers[name]
            j = split(candidates, each, " "); hit = 0
            for (e = 1; e <= j; ++e) if (each[e] in installed) { hit = 1; if (!(each[e] in seen)) { seen[each[e]] = 1; queue[++n] = each[e] } }
            if (hit) break
          }
        }
      }
    }')
declare -A in_closure=()
for p in $closure; do in_closure[$p]=1; done

# The packages owning each path, from dpkg's file lists in one pass ("pkg1 pkg2", or empty).
# dpkg records some files under /lib rather than /usr/lib (merged /usr): both spellings count.
declare -A owners=()
find_owners() {
  local paths
  paths=$(printf '%s\n' "$@" | sed -e 'p' -e 's|^/usr/lib/|/lib/|' | sort -u)
  local pkg path
  while IFS=$'\t' read -r pkg path; do
    owners[$path]+=" $pkg"
    owners[/usr$path]+=" $pkg"
  done < <(grep -F -x -H -f <(printf '%s\n' "$paths") /var/lib/dpkg/info/*.list |
    sed -E 's|^/var/lib/dpkg/info/([^:]+)(:[^.]*)?\.list:|\1\t|' || true)
}
owned_by_closure() {
  local o
  for o in ${owners[$1]:-}; do [ -n "${in_closure[$o]:-}" ] && return 0; done
  return 1
}

# The cache's entries: package configs (*_DIR) and what find modules found.
declare -a config_dirs=() found=()
while IFS= read -r line; do
  value=${line#*=}
  case "$value" in "$build"* | "$root"*) continue ;; esac
  if [[ ${line%%:*} == *_DIR && -d $value ]] && compgen -G "$value/*.cmake" >/dev/null; then
    config_dirs+=("$value")
  else
    found+=("$value"$'\t'"${line%%:*}")
  fi
done < <(grep -E '^[A-Za-z0-9_]+_(DIR|LIBRARY|INCLUDE_DIR)[A-Za-z0-9_]*:(PATH|FILEPATH)=/' "$cache" |
  grep -v -E 'NOTFOUND|^CMAKE_')
find_owners $(for d in "${config_dirs[@]}"; do ls "$d"/*.cmake; done)

# Each referenced path: "path<TAB>where<TAB>fatal". A config's files from packages outside the
# closure are not on a fresh machine (GTest includes GMockTargets.cmake OPTIONAL), so only the
# closure's own files count. A file their imported targets check for stops find_package when
# missing only where the config says FATAL_ERROR (Debian's Imath says STATUS of its absent
# Python binding).
refs=$(
  printf '%s\t0\n' "${found[@]}"
  for dir in "${config_dirs[@]}"; do
    own=()
    for f in "$dir"/*.cmake; do owned_by_closure "$f" && own+=("$f"); done
    if ((${#own[@]} == 0)); then
      printf '%s\t%s\t1\n' "$dir" "${dir##*/} (no file of this config comes from setup.sh's packages)"
      continue
    fi
    fatal=0
    grep -q 'FATAL_ERROR "The imported target' "${own[@]}" && fatal=1
    where="${dir##*/} config"
    cat "${own[@]}" |
      grep -h -o -E '_(cmake_import_check_files_for|IMPORT_CHECK_FILES_FOR)_[^ ]+ "[^"]+"' |
      sed -E 's/^[^"]*"([^"]*)"$/\1/' | sed 's|\${_IMPORT_PREFIX}|/usr|g' |
      while IFS= read -r f; do printf '%s\t%s\t%s\n' "$f" "$where" "$fatal"; done
    # CMake's generate step stops on any missing include directory of an imported target.
    cat "${own[@]}" | grep -h -o -E 'INTERFACE_INCLUDE_DIRECTORIES "[^"]+"' |
      sed -E 's/^[^"]*"([^"]*)"$/\1/' | tr ';' '\n' | sed 's|\${_IMPORT_PREFIX}|/usr|g' |
      grep -v -E '\$<|^$' | grep -v -E "$stripped_include_dirs" |
      while IFS= read -r f; do printf '%s\t%s\t1\n' "$f" "$where"; done
  done | sort -u
)
find_owners $(cut -f1 <<<"$refs")

failures=0
checked=0
while IFS=$'\t' read -r path where fatal; do
  [ -n "$path" ] || continue
  checked=$((checked + 1))
  if [ ! -e "$path" ]; then
    if ((fatal)); then
      echo "check_imported_files: $path (from $where) does not exist" >&2
      failures=$((failures + 1))
    fi
    continue
  fi
  if ! owned_by_closure "$path"; then
    echo "check_imported_files: $path (from $where) belongs to${owners[$path]:- no package}," \
      "which setup.sh's list does not install: add it there" >&2
    failures=$((failures + 1))
  fi
done <<<"$refs"

if ((failures)); then
  echo "check_imported_files: $failures of $checked referenced files are not installed by setup.sh" >&2
  exit 1
fi
echo "check_imported_files: all $checked files the build's CMake packages reference come from" \
  "setup.sh's packages"
