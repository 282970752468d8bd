#!/usr/bin/env bash
# Builds the core with AddressSanitizer + UndefinedBehaviorSanitizer (CMake option
# RT_SANITIZE=ON) into a venv and build folder of its own (build/asan-venv, build/asan; the
# normal install is untouched) and runs the C++-facing tests against it (docs/testing.md).
#   tests/sanitize.sh                 # the fast tier and the C++-heavy test files
#   tests/sanitize.sh tests/test_obj.py -k smooth   # or any pytest arguments
# PYTHON: the Python that has rt's dependencies (default python3). Any sanitizer report
# fails the run (UBSan halts on the first; ASan always does). RT_SANITIZE_NO_BUILD=1 reuses
# the last build.
set -euo pipefail
cd "$(dirname "$0")/.."
python=${PYTHON:-python3}
venv=build/asan-venv
if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
  # The dependencies come from $python's site-packages, added as a plain path (its .pth
  # files, among them the normal editable install of rt, are not run there).
  "$python" -c 'import site, sys; print("\n".join(p for p in site.getsitepackages() + [site.getusersitepackages()] if p))' \
    > "$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_path("purelib"))')/rt_deps.pth"
fi
if [ -z "${RT_SANITIZE_NO_BUILD:-}" ]; then
  echo "sanitize: building the core with RT_SANITIZE=ON into build/asan (a few minutes the first time)"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check --no-build-isolation --no-deps -e . \
    --config-settings=cmake.define.RT_SANITIZE=ON --config-settings=build-dir=build/asan
fi
# libstdc++ is preloaded too: Python is not linked with it, and ASan's __cxa_throw
# interceptor must find the real one at start ("CHECK failed: real___cxa_throw" otherwise,
# at the first C++ exception). Reports also go to build/asan/reports/ (a crashing child's
# stderr may be captured by a test).
reports=build/asan/reports
rm -rf "$reports" && mkdir -p "$reports"
export LD_PRELOAD="$(g++ -print-file-name=libasan.so) $(g++ -print-file-name=libstdc++.so)"
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:log_path=$PWD/$reports/asan
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=$PWD/$reports/ubsan
trap 'if ls "$reports"/* >/dev/null 2>&1; then echo "sanitize: reports in $reports:"; head -50 "$reports"/*; exit 1; fi' EXIT
"$venv/bin/python" -c 'import raytracer._core as c, sys; print("sanitize: core", c.__file__)'
if [ $# -gt 0 ]; then
  "$venv/bin/python" -m pytest -q -p no:cacheprovider "$@"
  exit
fi
# The C++-facing tests: everything that calls the core directly (shapes, meshes, CSG, the
# film, samplers, integrators, textures, the fuzz corpora), slow ones included, and the fast
# tier of the rest (which renders through the core too).
heavy="tests/test_obj.py tests/test_smooth_mesh.py tests/test_shapes.py tests/test_csg.py tests/test_blob.py
  tests/test_sampling.py tests/test_filters.py tests/test_progressive.py tests/test_adaptive.py tests/test_aov.py
  tests/test_bsdf.py tests/test_glossy.py tests/test_path.py tests/test_photon_map.py tests/test_photon.py
  tests/test_environment_sampling.py tests/test_environment_light.py tests/test_area_lights.py
  tests/test_sphere_lights.py tests/test_motion.py tests/test_cameras.py tests/test_textures.py
  tests/test_bumps.py tests/test_embree_crosscheck.py tests/test_number_ranges.py tests/test_fuzz_corpus.py
  tests/test_image_hashes.py"
"$venv/bin/python" -m pytest -q -p no:cacheprovider $heavy
# Left out: the install script's test (no core), and a test that limits its child's address
# space (ASan's shadow memory cannot be reserved under ulimit -v).
"$venv/bin/python" -m pytest -q -p no:cacheprovider -m "not slow" --deselect tests/test_install_script.py \
  --deselect tests/test_cli_errors.py::test_exponential_instancing_is_refused_quickly
