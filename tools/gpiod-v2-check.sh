#!/usr/bin/env bash
# hal/gpio built and tested against libgpiod v2, the API newer distributions ship
# (Debian 13, Ubuntu 24.04), on this Debian 12 machine whose own libgpiod-dev is v1.
# Not part of the README's test command (that one tests v1); see docs/realtime.md, "GPIO".
#   tools/gpiod-v2-check.sh
# 1. Fetches Debian 13's source of libgpiod 2.2.1 (apt-get source, from a deb-src entry
#    for trixie that it adds to apt: source packages only, nothing installs from it),
#    checks the upstream tarball's SHA-256 and builds the C library into
#    build/libgpiod2/prefix (about 30 s).
# 2. Configures kata in build/gpiod2 with that libgpiod first on PKG_CONFIG_PATH and
#    checks that hal/gpio chose gpiod_lines_v2.cpp.
# 3. Builds and runs, under umockdev, the suites that use the real library: the adapter's
#    (hal_gpio_umockdev_tests) and `kata run --gpio` (kata_run_umockdev_tests); and
#    `kata --version`, which names the libgpiod loaded.
# Needs root the first time (the apt entry). Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."

version=2.2.1
tarball=libgpiod_$version.orig.tar.xz
# The upstream release tarball in Debian's libgpiod 2.2.1-2 (trixie).
sha256=0e948049c309b87c220fb24ee0d605d7cd5b72f22376e608470903fffa2d4b18
work=build/libgpiod2
prefix=$PWD/$work/prefix
fail() {
  echo "gpiod-v2-check: $*" >&2
  exit 1
}

if [ ! -f "$prefix/lib/pkgconfig/libgpiod.pc" ]; then
  mkdir -p $work
  if [ ! -f $work/$tarball ]; then
    sources=/etc/apt/sources.list.d/kata-trixie-src.sources
    if ! grep -qs "Suites: trixie" $sources; then
      [ "$(id -u)" -eq 0 ] || fail "needs root once, to add $sources (deb-src for Debian 13)"
      printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: trixie\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' >$sources
      apt-get update -qq
    fi
    # apt-get may fail on a part it does not need (the .dsc has answered 404 on a
    # mirror mid-update); the tarball and its checksum below decide.
    (cd $work && apt-get source --download-only libgpiod/trixie >apt-source.log 2>&1) ||
      echo "gpiod-v2-check: apt-get source reported an error ($work/apt-source.log); checking what it fetched"
    [ -f $work/$tarball ] || fail "apt-get source did not fetch $tarball ($work/apt-source.log)"
  fi
  echo "$sha256  $work/$tarball" | sha256sum -c --quiet - || fail "$tarball: SHA-256 differs from $sha256"
  rm -rf $work/libgpiod-$version
  tar -C $work -xf $work/$tarball
  (cd $work/libgpiod-$version &&
    ./configure --prefix="$prefix" --disable-tools --disable-bindings-cxx --disable-tests --disable-static \
      >../configure.log 2>&1 && make -j"$(nproc)" >../make.log 2>&1 && make install >../install.log 2>&1) ||
    fail "building libgpiod $version failed (logs in $work)"
  echo "gpiod-v2-check: libgpiod $version built into $prefix"
fi

PKG_CONFIG_PATH=$prefix/lib/pkgconfig cmake -S . -B build/gpiod2 -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  >build/gpiod2.configure.log 2>&1 || fail "configure failed (build/gpiod2.configure.log)"
grep -q "hal/gpio: libgpiod $version, API v2" build/gpiod2.configure.log ||
  fail "hal/gpio did not choose the v2 API: $(grep 'hal/gpio' build/gpiod2.configure.log)"
cmake --build build/gpiod2 --target hal_gpio_tests hal_gpio_umockdev_tests kata kata_run_umockdev_tests \
  >build/gpiod2.build.log 2>&1 || { tail -30 build/gpiod2.build.log; fail "build failed"; }
echo "gpiod-v2-check: $(build/gpiod2/tools/kata --version | grep -- --gpio)"
build/gpiod2/tools/kata --version | grep -q "libgpiod $version (v2 API)" || fail "kata does not load libgpiod $version"
status=0
ctest --test-dir build/gpiod2 -L umockdev -R "Gpio" --output-on-failure -j2 >build/gpiod2.ctest.log 2>&1 || status=$?
grep -E "tests passed|Failed|Not Run" build/gpiod2.ctest.log || true
[ $status -eq 0 ] || fail "tests failed against v2 (build/gpiod2.ctest.log)"
echo "gpiod-v2-check: hal/gpio and kata run --gpio pass on libgpiod $version (v2 API)"
