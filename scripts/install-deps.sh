#!/usr/bin/env bash
# Installs tcpcal's build and test dependencies from Debian 12's archive, once.
# Idempotent: packages already present are not touched, and apt is not called at all when
# nothing is missing. Both README commands (`make demo`, `make test`) and CI call this.
set -euo pipefail

packages=(
  build-essential cmake pkg-config clang-format
  libeigen3-dev libopencv-dev libceres-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev libsqlite3-dev
  libspng-dev libturbojpeg0-dev  # image files (vision/image_file.h)
  libaravis-dev libusb-1.0-0-dev  # capture layer; aravis-0.8.pc requires libusb-1.0.pc
  chromium
)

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
