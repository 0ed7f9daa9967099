#!/usr/bin/env bash
# Installs every Debian 12 package that navcal's build, tests and main job need.
# Run as root (or with sudo) on a fresh Debian 12. Only Debian's archive is used.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
PACKAGES=(
  build-essential cmake g++ git pkg-config ca-certificates python3
  libopencv-dev libeigen3-dev libbox2d-dev libosmesa6-dev libavformat-dev libavcodec-dev libavutil-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libasio-dev libfmt-dev libzstd-dev liblz4-dev
  gnuplot-nox clang-format clang-tidy socat
  clang-14 libfuzzer-14-dev libclang-rt-14-dev ninja-build
  slurmctld slurmd slurm-client munge
)
# Nothing to do when every package is already there (a second call makes no network request).
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then exit 0; fi
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
