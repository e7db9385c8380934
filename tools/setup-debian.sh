#!/usr/bin/env bash
# Installs, with apt-get, exactly the Debian 12 packages kata builds and tests with.
# Idempotent: packages already present are left as they are. Needs root (or sudo).
set -euo pipefail

packages=(
  # build
  g++ cmake pkg-config ninja-build
  # engine, HAL and the command line
  libeigen3-dev libusb-1.0-0-dev libgpiod-dev zlib1g-dev
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev
  # pictures and the reference display
  libpng-dev libfreetype-dev libfontconfig-dev fonts-dejavu-core libsdl2-dev
  # the control datagram's HMAC-SHA256 (libcrypto)
  libssl-dev
  # the OSC sink (liblo) and the web display's server (civetweb); liblo's oscdump and a
  # headless chromium are the receivers of their tests (docs/display.md)
  liblo-dev liblo-tools libcivetweb-dev chromium-headless-shell
  # the service: sd_notify and the journal (libsystemd); the .deb and its checks
  libsystemd-dev dpkg-dev systemd
  # the .deb's manual page (from --help) and Debian's checks of the package
  help2man lintian
  # tests, benchmarks, fuzzing
  googletest libgtest-dev libgmock-dev libbenchmark-dev libnanoflann-dev umockdev libumockdev-dev
  clang libclang-rt-14-dev
  # formatting (checked by the tests) and static analysis
  clang-format clang-tidy
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
echo "setup: installing ${missing[*]}"
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
