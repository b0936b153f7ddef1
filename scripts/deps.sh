#!/bin/sh
# Installs what fiberfluid needs on Debian or Ubuntu when it is missing.
#   scripts/deps.sh          build and test dependencies
#   scripts/deps.sh --bench  also the benchmark-only references (OpenBLAS, LAPACKE)
#   scripts/deps.sh --valgrind  also valgrind (make valgrind)
#   scripts/deps.sh --fuzz   also clang, whose libFuzzer the fuzz targets use (make fuzz)
#   scripts/deps.sh --coverage  also gcovr (make coverage)
#   scripts/deps.sh --cmake  also cmake, ninja and clang (tests/cmake/build.sh)
# As root (or with sudo available) it runs apt-get; otherwise it prints the exact command.
set -eu

packages="libsuitesparse-dev libccd-dev check pkg-config"
case "${1:-}" in
--bench) packages="$packages libopenblas-dev liblapacke-dev" ;;
--fuzz) packages="$packages clang" ;;
--valgrind) packages="$packages valgrind" ;;
--coverage) packages="$packages gcovr" ;;
--cmake) packages="$packages cmake ninja-build clang" ;;
esac

missing=""
for p in $packages; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $p"
    fi
done
[ -z "$missing" ] && exit 0

if ! command -v apt-get >/dev/null 2>&1; then
    echo "fiberfluid needs:$missing (no apt-get here: install them with your package manager)" >&2
    exit 1
fi

if [ "$(id -u)" = 0 ]; then
    sudo=""
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    sudo="sudo"
else
    echo "fiberfluid needs:$missing. Run:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y$missing" >&2
    exit 1
fi

echo "installing:$missing"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq $missing
