#!/usr/bin/env bash
# Installs the Debian 12 packages mbk needs (apt-get only; idempotent: installs only what is
# missing, and says what it installs).
#   scripts/install-deps.sh           build + tests (what scripts/test.sh and scripts/demo.sh need)
#   scripts/install-deps.sh --fuzz    + clang and its fuzzer/sanitizer runtime (preset `fuzz`)
#   scripts/install-deps.sh --bench   + the Python peers of bench/peers/ (pandas, OpenCV, PyTorch)
#   scripts/install-deps.sh --reference  + what tests/reference/gen_*.py need to regenerate references
#   scripts/install-deps.sh --all     everything above
set -euo pipefail

# Build and test: compiler, CMake + Ninja, the libraries, and the Python packages that the
# tests' optional conversions use (tests never run Python for reference values; those are
# generated once by tests/reference/gen_*.py and committed).
packages=(
  g++ cmake ninja-build pkg-config ccache
  libeigen3-dev libxtensor-dev
  nlohmann-json3-dev libtomlplusplus-dev libpugixml-dev zlib1g-dev libstb-dev
  catch2 libbenchmark-dev
  libopencv-dev libopencv-contrib-dev libceres-dev  # contrib: aruco (ChArUco boards)
  python3 python3-numpy python3-scipy python3-h5py
  chromium  # the report test renders report.html headless (skipped when absent)
)
fuzz_packages=(clang libclang-rt-14-dev)
reference_packages=(python3-statsmodels)
bench_packages=(python3-pandas python3-opencv python3-torch hyperfine)

for arg in "$@"; do
  case "$arg" in
    --fuzz) packages+=("${fuzz_packages[@]}") ;;
    --bench) packages+=("${bench_packages[@]}") ;;
    --reference) packages+=("${reference_packages[@]}") ;;
    --all) packages+=("${fuzz_packages[@]}" "${bench_packages[@]}" "${reference_packages[@]}") ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "install-deps.sh: unknown option $arg (see --help)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: not root and no sudo; install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
