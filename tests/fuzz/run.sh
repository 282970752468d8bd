#!/usr/bin/env bash
# Runs rt's fuzz targets for a bounded time each (RT_FUZZ_SECONDS, default 60):
#   obj    tests/fuzz/obj_fuzzer.cpp, libFuzzer over the OBJ parser (ext/shapes/mesh.cpp)
#          built with AddressSanitizer and UndefinedBehaviorSanitizer (Debian's clang-14);
#   image  tests/fuzz/image_fuzzer.py, atheris over the texture, environment and `rt info`
#          readers (PNG, JPEG, EXR).
# Seeds: tests/fuzz/obj/ and tests/fuzz/images/. What a run adds to the corpus, its logs and
# any crashing input go to RT_FUZZ_DIR (default build/fuzz/), never into the repository.
# Exit 1 with the crashing input's path if a target finds a bug; .ci/run runs this.
# Replay one input: build/fuzz/obj_fuzzer FILE, or python3 tests/fuzz/image_fuzzer.py FILE.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${RT_FUZZ_SECONDS:-60}
out=${RT_FUZZ_DIR:-build/fuzz}
targets=${*:-obj image}
mkdir -p "$out/corpus/obj" "$out/corpus/images" "$out/crashes"
python=${PYTHON:-python3}

report() {  # NAME LOG STATUS
  local runs
  runs=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$2" | tail -1 || true)
  if [ "$3" = 0 ]; then
    echo "fuzz $1: ${runs:-ran}, nothing found (log: $2)"
  else
    echo "fuzz $1: FOUND A BUG (exit $3); the input is in $out/crashes/, the end of $2:"
    grep -v '^#\|Uses:\|^"\|^INFO' "$2" | tail -40
    return 1
  fi
}

status=0
for t in $targets; do
  case $t in
    obj)
      cxx=${CXX_FUZZ:-$(command -v clang++-14 || command -v clang++)}
      "$cxx" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
        -Iext tests/fuzz/obj_fuzzer.cpp ext/shapes/mesh.cpp -o "$out/obj_fuzzer"
      rc=0
      "$out/obj_fuzzer" -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
        -dict=tests/fuzz/obj.dict -artifact_prefix="$out/crashes/obj-" \
        "$out/corpus/obj" tests/fuzz/obj > "$out/obj.log" 2>&1 || rc=$?
      report obj "$out/obj.log" $rc || status=1
      ;;
    image)
      rc=0
      "$python" tests/fuzz/image_fuzzer.py -max_total_time="$seconds" -max_len=8192 -timeout=20 \
        -rss_limit_mb=3072 -artifact_prefix="$out/crashes/image-" \
        "$out/corpus/images" tests/fuzz/images > "$out/image.log" 2>&1 || rc=$?
      report image "$out/image.log" $rc || status=1
      ;;
    *) echo "fuzz: unknown target '$t' (obj, image)"; exit 2 ;;
  esac
done
exit $status
