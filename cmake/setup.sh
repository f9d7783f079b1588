#!/usr/bin/env bash
# Installs the Debian packages listed in cmake/debian-packages.txt that are not installed yet.
# Idempotent: a machine that has everything installs nothing and asks no package server.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
list="$here/debian-packages.txt"

mapfile -t wanted < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' "$list")
missing=()
for pkg in "${wanted[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done

# Node.js runs the Khronos glTF validator in the tests. A machine that already has npm (from any
# source) keeps it: Debian's npm package would conflict with a Node.js that bundles its own.
if ! command -v npm >/dev/null 2>&1; then missing+=(nodejs npm); fi

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#wanted[@]} packages already installed" >&2
else
  echo "setup: installing ${#missing[@]} missing packages: ${missing[*]}" >&2
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

# The validator itself, pinned by tests/exporters/package-lock.json.
validator="$here/../tests/exporters"
if [[ ! -f "$validator/node_modules/gltf-validator/package.json" ]]; then
  echo "setup: installing the Khronos glTF validator (npm ci in tests/exporters)" >&2
  npm ci --prefix "$validator" --no-audit --no-fund --loglevel=error >&2
fi
