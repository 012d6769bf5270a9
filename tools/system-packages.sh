#!/usr/bin/env bash
# Usage: tools/system-packages.sh demo|test. Installs the Debian packages of tools/system-packages.txt that the
# target needs (second column: `all` or the target) and are missing: as root with apt-get, through sudo when it
# works without a password; otherwise says in one line what to install and exits 2.
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:-test}
missing=()
while read -r pkg need _ || [ -n "${pkg:-}" ]; do
    case "$pkg" in '' | '#'*) continue ;; esac
    [ "$need" = all ] || [ "$need" = "$target" ] || continue
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$pkg")
    fi
done < tools/system-packages.txt
[ ${#missing[@]} -eq 0 ] && exit 0
if ! command -v apt-get >/dev/null 2>&1; then
    echo "lieshape: missing system packages (${missing[*]}); install them with your package manager" >&2
    exit 2
fi
if [ "$(id -u)" -eq 0 ]; then
    SUDO=()
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    SUDO=(sudo -n)
else
    echo "lieshape: missing system packages; run: sudo apt-get install -y ${missing[*]}" >&2
    exit 2
fi
echo "installing system packages: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -qq
"${SUDO[@]}" apt-get install -y -qq "${missing[@]}" >/dev/null
