#!/usr/bin/env bash
# Installs tcpcal's dependencies from Debian 12's archive, once: what the build needs, and with
# --test also what the test suite needs. Idempotent: packages already present are not touched,
# and apt is not called at all when nothing is missing. `make demo` calls it without --test (a
# newcomer's first run installs no test tools or browser), `make test` and CI with --test.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libceres-dev libcli11-dev nlohmann-json3-dev libsqlite3-dev
  # OpenCV's CMake package comes with libopencv-dev only; the build links core, imgproc, calib3d
  # and features2d (not imgcodecs: PNG and JPEG go through libspng and libturbojpeg).
  libopencv-dev libspng-dev libturbojpeg0-dev
  libaravis-dev libusb-1.0-0-dev  # capture layer; aravis-0.8.pc requires libusb-1.0.pc
)
if [ "${1:-}" = "--test" ]; then
  packages+=(
    clang-format libgtest-dev libgmock-dev googletest libbenchmark-dev
    chromium  # the report's rendering check
    pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module and its tests
    clang-14 libfuzzer-14-dev libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer, ASan, UBSan
  )
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  sudo_cmd=(sudo)
fi
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
  "${missing[@]}"
