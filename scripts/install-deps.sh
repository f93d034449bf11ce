#!/usr/bin/env bash
# Installs the Debian packages vfix needs, only those that are missing.
# Idempotent: when everything is present it prints one line and changes nothing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev liburdfdom-dev liburdfdom-headers-dev libnlopt-cxx-dev
  catch2 libyaml-cpp-dev nlohmann-json3-dev libbenchmark-dev
  locales
  # Python bindings (python/, docs/python.md), their tests, and the plot scripts.
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-yaml
  chromium   # the viewer's browser tests (tests/viewer/)
  clang-format-14   # the style test (.clang-format)
)
# The viewer bundle (viewer/) needs node and npm; a node already on PATH is used as is
# (Debian's nodejs conflicts with a node installed another way).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  packages+=(nodejs npm)
fi
# Fuzzing and sanitizer builds use clang-14 and its runtime.
if [[ "${VFIX_WITH_FUZZ:-0}" == "1" ]]; then
  packages+=(clang-14 libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# The viewer's npm packages (three, uPlot, esbuild, puppeteer-core, pinned by
# viewer/package-lock.json) into viewer/node_modules; puppeteer-core downloads no browser.
ensure_viewer_packages() {
  local root; root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  [[ -d "$root/viewer/node_modules/esbuild" && -d "$root/viewer/node_modules/puppeteer-core" ]] && return 0
  command -v npm >/dev/null || { echo "install-deps: npm not found: viewer packages not installed"; return 0; }
  echo "install-deps: npm ci in viewer/"
  (cd "$root/viewer" && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund) ||
    echo "install-deps: npm ci failed: the committed viewer bundle is used and the browser tests are skipped"
}

# The kinematics tests load URDFs under a decimal-comma locale (de_DE.UTF-8); generate it
# (from the `locales` package) if it is missing. Runs after the packages are in place.
ensure_locale() {
  if locale -a 2>/dev/null | grep -qi '^de_DE\.utf-\?8$'; then return 0; fi
  echo "install-deps: generating the de_DE.UTF-8 locale"
  local sudo_l=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "install-deps: not root: de_DE.UTF-8 not generated (the locale test will be skipped)"; return 0; }
    sudo_l=(sudo)
  fi
  "${sudo_l[@]}" localedef -i de_DE -f UTF-8 de_DE.UTF-8 ||
    echo "install-deps: could not generate de_DE.UTF-8 (the locale test will be skipped)"
}

if [[ ${#missing[@]} -eq 0 ]]; then
  ensure_locale
  ensure_viewer_packages
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  if ! command -v sudo >/dev/null; then
    echo "install-deps: missing packages and not root; run as root, or install sudo, or:" >&2
    echo "  apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 1
  fi
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
if ! "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"; then
  "${sudo_cmd[@]}" apt-get update
  "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi
ensure_locale
ensure_viewer_packages
