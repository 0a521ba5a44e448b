#!/usr/bin/env bash
# Installs the Debian packages headcount builds and tests with; idempotent, skips what is present.
set -euo pipefail
PKGS=(build-essential cmake ninja-build pkg-config
      libmodbus-dev libgpiod-dev libeigen3-dev
      libopencv-core-dev libopencv-imgproc-dev libopencv-calib3d-dev libopencv-video-dev libopencv-imgcodecs-dev
      libusb-1.0-0-dev libdc1394-dev libpng-dev
      googletest libgtest-dev
      mbpoll python3-pymodbus python3-serial-asyncio socat valgrind ccache clang libclang-rt-14-dev procps python3)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "ci/deps.sh: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq || true
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
