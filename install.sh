#!/usr/bin/env bash
# Installs rt and everything it needs on Debian 12 with Python 3.11: Debian's Embree 3 and
# a C++ toolchain through apt-get, then this checkout through pip into the Python that
# `python3` runs, as an editable install: the Python code runs from this folder (so `rt`,
# `python3 -m raytracer` and the tests work from anywhere, the repository root included),
# and the compiled core is built once into site-packages. Run it again after changing ext/.
# `--test` adds the test and lint dependencies (and Debian's chromium, for the HTML report's
# test, and clang-format).
# Run as root (or as a user who may sudo).
set -euo pipefail
cd "$(dirname "$0")"

extras=""
if [ "${1:-}" = "--test" ]; then extras="[test]"; fi

sudo=""
if [ "$(id -u)" != 0 ]; then sudo="sudo"; fi

packages="libembree-dev cmake g++ make python3-dev python3-pip"
# The batch report's test renders it in a headless browser; .ci/run checks the C++ layout.
if [ -n "$extras" ]; then packages="$packages chromium clang-format"; fi
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "install.sh: apt-get install$missing" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends $missing >/dev/null
fi

# Debian's own python3 refuses pip installs outside a venv (PEP 668); this script is the
# machine's installer, so it says so explicitly there. Other Pythons (venv, pyenv) need nothing.
pipflags=""
if python3 -c 'import sys, sysconfig, os; sys.exit(0 if os.path.exists(os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED")) and sys.prefix == sys.base_prefix else 1)'; then
  pipflags="--break-system-packages"
fi
# The build tools are installed beside rt and the build reuses them (no isolated build
# environment), so build/ stays valid and running this again after a change to ext/
# recompiles only what changed.
python3 -m pip install -q $pipflags --disable-pip-version-check "scikit-build-core>=0.10" "pybind11>=3.0"
python3 -m pip install -q $pipflags --disable-pip-version-check --no-build-isolation -e ".$extras"
