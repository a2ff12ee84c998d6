#!/usr/bin/env bash
# Installs what the build needs (Debian 12 packages, npm packages for the web pages), then
# configures and builds incrementally into build/. Idempotent: present packages are skipped.
# Sourced by scripts/demo.sh and scripts/test.sh; can also be run on its own.
set -euo pipefail

RIO10_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
RIO10_BUILD="${RIO10_BUILD:-$RIO10_ROOT/build}"

RIO10_APT_PACKAGES=(
  build-essential cmake ninja-build pkg-config git clang-format
  libeigen3-dev libopencv-dev libembree-dev libopenimageio-dev libcpp-httplib-dev
  libsqlite3-dev nlohmann-json3-dev libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libqhull-dev libsodium-dev libtinyobjloader-dev libnanoflann-dev libzstd-dev
  liblz4-dev libxxhash-dev
  python3-dev pybind11-dev python3-numpy python3-matplotlib python3-pytest python3-yaml
  libspng-dev libturbojpeg0-dev libdeflate-dev zlib1g-dev libpng-dev sqlite3 libpq-dev postgresql
  nodejs npm chromium nginx
)

rio10_log() { printf '[rio10 setup] %s\n' "$*" >&2; }

rio10_install_apt_packages() {
  local missing=()
  local package
  for package in "${RIO10_APT_PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$package")
    fi
  done
  # node and npm may come from elsewhere than Debian (a machine image, nvm): accept those.
  if command -v node >/dev/null && command -v npm >/dev/null; then
    local filtered=()
    for package in "${missing[@]}"; do
      [[ "$package" == nodejs || "$package" == npm ]] || filtered+=("$package")
    done
    missing=("${filtered[@]}")
  fi
  if ((${#missing[@]} == 0)); then
    return
  fi
  rio10_log "installing ${#missing[@]} Debian packages: ${missing[*]}"
  local sudo=()
  [[ $(id -u) -eq 0 ]] || sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
}

rio10_install_npm_packages() {
  [[ -f "$RIO10_ROOT/web/package-lock.json" ]] || return 0
  local stamp="$RIO10_ROOT/web/node_modules/.rio10-lock-stamp"
  if [[ -f "$stamp" ]] && cmp -s "$stamp" "$RIO10_ROOT/web/package-lock.json"; then
    return
  fi
  rio10_log "installing npm packages (web/package-lock.json)"
  (cd "$RIO10_ROOT/web" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  cp "$RIO10_ROOT/web/package-lock.json" "$stamp"
}

rio10_build() {
  if [[ ! -f "$RIO10_BUILD/build.ninja" ]]; then
    cmake -S "$RIO10_ROOT" -B "$RIO10_BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  fi
  cmake --build "$RIO10_BUILD" -j "$(nproc)"
}

rio10_install_apt_packages
rio10_install_npm_packages
rio10_build
