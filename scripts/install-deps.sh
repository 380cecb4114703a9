#!/usr/bin/env bash
# Installs the Debian 12 packages timerig builds and tests against, only when some are missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libgpiod-dev libusb-1.0-0-dev libhidapi-dev libaravis-dev libcamera-dev
  libopencv-dev libjpeg62-turbo-dev libeigen3-dev catch2 libsqlite3-dev sqlite3 libpq-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libfmt-dev libspdlog-dev
  umockdev libumockdev-dev pps-tools linux-libc-dev
  qemu-system-arm gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi
  postgresql clang libclang-rt-14-dev lld
  chromium python3-jsonschema
  libzstd-dev libtinyxml2-dev libcpp-httplib-dev libsdformat-dev prometheus libcap-dev libcap2-bin
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "installing Debian packages: ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
