#!/bin/sh
# toolchain.sh: install the Debian packages `make mcu` needs, only those
# missing (tools/mcu/README.md). Usage: sh tools/mcu/toolchain.sh [qemu]
# Needs root or sudo only when something is missing. Off Debian (no dpkg) it
# installs nothing and the build uses whatever arm-none-eabi-gcc is on PATH.
set -e
want="gcc-arm-none-eabi libnewlib-arm-none-eabi picolibc-arm-none-eabi"
[ "${1:-}" = qemu ] && want="$want qemu-system-arm gdb-multiarch"
command -v dpkg-query >/dev/null 2>&1 || exit 0
missing=""
for p in $want; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "mcu: installing$missing" >&2
if [ "$(id -u)" -eq 0 ]; then SUDO=""; elif command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    echo "mcu: root is needed to install$missing (apt-get install$missing)" >&2
    exit 1
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq || echo "mcu: apt-get update failed; trying the install anyway" >&2
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
