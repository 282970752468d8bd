#!/usr/bin/env bash
# Installs rt and everything it needs on Debian 12 with Python 3.11: Debian's Embree 3 and
# a C++ toolchain through apt-get, then this checkout through pip into the Python that
# `python3` runs, as an editable install: the Python code runs from this folder (so `rt`,
# `python3 -m raytracer` and the tests work from anywhere, the repository root included),
# and the compiled core is built once into site-packages. Run it again after changing ext/.
# `--test` adds the test and lint dependencies (and Debian's chromium, for the HTML report's
# test, clang-format, and clang with libFuzzer for tests/fuzz/run.sh).
# Run as root (or as a user who may sudo).
set -euo pipefail
cd "$(dirname "$0")"

extras=""
if [ "${1:-}" = "--test" ]; then extras="[test]"; fi

# One line a step, so a slow step is not mistaken for a hang; the tools' own output is kept
# quiet (-q) unless they fail.
started=$SECONDS
say() { echo "install.sh: $*"; }

sudo=""
if [ "$(id -u)" != 0 ]; then sudo="sudo"; fi

packages="libembree-dev libopenvdb-dev libboost-iostreams-dev cmake g++ make python3-dev python3-pip"
# The batch report's test renders it in a headless browser; .ci/run checks the C++ layout.
if [ -n "$extras" ]; then packages="$packages chromium clang-format clang-14 libclang-rt-14-dev"; fi
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  say "[1/4] Debian packages: apt-get install$missing"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends $missing >/dev/null
else
  say "[1/4] Debian packages: all there ($packages)"
fi

# Debian's own python3 refuses pip installs outside a venv (PEP 668); this script is the
# machine's installer, so it says so explicitly there. Other Pythons (venv, pyenv) need nothing.
pipflags=""
if python3 -c 'import sys, sysconfig, os; sys.exit(0 if os.path.exists(os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED")) and sys.prefix == sys.base_prefix else 1)'; then
  pipflags="--break-system-packages"
fi
pip="python3 -m pip install -q $pipflags --disable-pip-version-check"

# The build tools are installed beside rt and the build reuses them (no isolated build
# environment), so build/ stays valid and running this again after a change to ext/
# recompiles only what changed.
say "[2/4] build tools: scikit-build-core, pybind11 (pip)"
$pip "scikit-build-core>=0.10" "pybind11>=2.12"

if [ -d build ]; then
  say "[3/4] building the C++ core (ext/): only what changed since the last build"
else
  say "[3/4] building the C++ core (ext/): about 3 minutes on 2 cores the first time"
fi
# rt itself, editable, without its dependencies: the next step installs those.
$pip --no-build-isolation --no-deps -e .

# The dependencies as pyproject.toml lists them (and the test extra's with --test).
mapfile -t deps < <(python3 - "$extras" <<'PY'
import sys, tomllib
project = tomllib.load(open("pyproject.toml", "rb"))["project"]
deps = project["dependencies"] + (project["optional-dependencies"]["test"] if sys.argv[1] else [])
print("\n".join(deps))
PY
)
say "[4/4] installing rt's Python dependencies (pip): ${deps[*]}"
$pip "${deps[@]}"

elapsed=$((SECONDS - started))
say "done in $((elapsed / 60))m$(printf %02d $((elapsed % 60)))s: $(python3 -m raytracer --version) for $(command -v python3)"
