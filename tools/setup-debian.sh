#!/usr/bin/env bash
# Installs, with apt-get, exactly the Debian 12 packages kata builds and tests with.
# Idempotent: packages already present are left as they are. Needs root (or sudo).
#   tools/setup-debian.sh                  the packages of the build and the tests
#   tools/setup-debian.sh --cross aarch64  also the aarch64 cross compiler, qemu-user and
#                                          the arm64 libraries the kata target links
#                                          (dpkg --add-architecture arm64; the README's
#                                          test command asks for it: tools/cross-check.sh)
set -euo pipefail

cross=""
case "${1:-}" in
  "") ;;
  --cross)
    cross=${2:-}
    [ "$cross" = aarch64 ] || { echo "setup: --cross takes aarch64 (the one cross build checked; docs/cross-builds.md)" >&2; exit 2; }
    ;;
  -h | --help)
    sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'
    exit 0
    ;;
  *)
    echo "setup: unknown argument '$1' (see --help)" >&2
    exit 2
    ;;
esac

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
foreign_architecture=""
if [ -n "$cross" ]; then
  foreign_architecture=arm64
  packages+=(
    g++-aarch64-linux-gnu qemu-user
    # what the kata target links, for arm64 (the header-only ones are shared)
    zlib1g-dev:arm64 libtomlplusplus-dev:arm64 libssl-dev:arm64 libsystemd-dev:arm64
    libusb-1.0-0-dev:arm64 libgpiod-dev:arm64 libpng-dev:arm64 libfreetype-dev:arm64 libfontconfig-dev:arm64
  )
fi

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
if [ -n "$foreign_architecture" ] && ! dpkg --print-foreign-architectures | grep -qx "$foreign_architecture"; then
  echo "setup: dpkg --add-architecture $foreign_architecture"
  "${sudo_cmd[@]}" dpkg --add-architecture "$foreign_architecture"
fi
echo "setup: installing ${missing[*]}"
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
