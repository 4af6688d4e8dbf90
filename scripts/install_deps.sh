#!/usr/bin/env bash
# Installs the Debian packages vismap needs (idempotent). `--check` only reports whether
# all are present (exit 1 when something is missing). `--with-fuzz` adds the optional group
# that only `make fuzz` needs (clang and its libFuzzer/sanitizer runtimes).
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libopencv-dev libceres-dev libsuitesparse-dev libflann-dev
  libgeographiclib-dev nlohmann-json3-dev libcli11-dev libbz2-dev libpng-dev libdeflate-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format clang-tidy
  python3-numpy python3-matplotlib python3-opencv
  chromium  # the headless browser of tests/report_browser_test.py (report.html)
  parallel  # GNU parallel: `vismap study export --parallel` and its test (docs/studies.md)
)
FUZZ_PACKAGES=(clang-14 libclang-rt-14-dev)
check=0
for arg in "$@"; do
  case "$arg" in
    --check) check=1 ;;
    --with-fuzz) PACKAGES+=("${FUZZ_PACKAGES[@]}") ;;
    *) echo "usage: install_deps.sh [--check] [--with-fuzz]" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "$check" -eq 1 ]; then
  [ ${#missing[@]} -eq 0 ] && exit 0
  echo "missing Debian packages: ${missing[*]}" >&2
  exit 1
fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "all ${#PACKAGES[@]} Debian packages are installed"
  exit 0
fi
echo "installing: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
