"""install.sh says what it is doing, one line a step, in order: run here with apt-get,
dpkg-query and pip replaced by stand-ins that only log what they were asked, so nothing is
installed or built."""
from __future__ import annotations

import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _stand_ins(bin_dir: Path, log: Path, missing: str) -> None:
    bin_dir.mkdir()
    tools = {
        # python3: pip and rt are logged (rt answers --version); everything else is real
        "python3": f"""#!/bin/bash
if [ "$1 $2" = "-m pip" ]; then echo "pip ${{*:3}}" >> {log}; exit 0; fi
if [ "$1 $2" = "-m raytracer" ]; then echo "rt 0.1.0"; exit 0; fi
exec {sys.executable} "$@"
""",
        "dpkg-query": f"""#!/bin/bash
for p in {missing}; do [ "${{@: -1}}" = "$p" ] && exit 1; done
printf 'install ok installed'
""",
        "apt-get": f"""#!/bin/bash\necho "apt-get $*" >> {log}\n""",
        "sudo": """#!/bin/bash\nexec "$@"\n""",
    }
    for name, text in tools.items():
        (bin_dir / name).write_text(text)
        (bin_dir / name).chmod(0o755)


def _run(tmp_path: Path, *args: str, missing: str = ""):
    log = tmp_path / "log"
    log.touch()
    _stand_ins(tmp_path / "bin", log, missing)
    env = {**os.environ, "PATH": f"{tmp_path / 'bin'}{os.pathsep}{os.environ['PATH']}"}
    r = subprocess.run(["bash", str(ROOT / "install.sh"), *args], capture_output=True, text=True, env=env,
                       timeout=60)
    return r, log.read_text().splitlines()


def test_a_line_a_step_in_order(tmp_path):
    r, log = _run(tmp_path)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert [x.split(" ")[1] for x in lines] == ["[1/4]", "[2/4]", "[3/4]", "[4/4]", "done"], lines
    assert all(x.startswith("install.sh: ") for x in lines)
    assert "Debian packages: all there" in lines[0] and "build tools" in lines[1]
    assert "building the C++ core" in lines[2] and "Python dependencies" in lines[3]
    assert re.fullmatch(r"install\.sh: done in \d+m\d\ds: rt 0\.1\.0 for .*python3", lines[4]), lines[4]
    # what ran: the build tools, rt without its dependencies (the build), then pyproject's list
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert len(log) == 3 and not any(x.startswith("apt-get") for x in log)
    assert "scikit-build-core" in log[0] and "pybind11" in log[0]
    assert log[1].endswith("--no-build-isolation --no-deps -e .")
    assert log[2].endswith(" ".join(project["dependencies"]))


def test_missing_debian_packages_are_named_and_installed(tmp_path):
    r, log = _run(tmp_path, missing="cmake libembree-dev")
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[0] == "install.sh: [1/4] Debian packages: apt-get install libembree-dev cmake"
    assert log[0] == "apt-get update -qq"
    assert log[1].startswith("apt-get install") and log[1].endswith("libembree-dev cmake")


def test_openvdb_comes_with_embree(tmp_path):
    # The core links Debian's OpenVDB (.vdb grids); its CMake module needs Boost iostreams.
    r, log = _run(tmp_path, missing="libembree-dev libopenvdb-dev libboost-iostreams-dev")
    assert r.returncode == 0, r.stderr
    assert log[1].startswith("apt-get install") and log[1].endswith("libembree-dev libopenvdb-dev libboost-iostreams-dev")


def test_the_test_extra_adds_its_packages(tmp_path):
    r, log = _run(tmp_path, "--test")
    assert r.returncode == 0, r.stderr
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert log[-1].endswith(" ".join(project["dependencies"] + project["optional-dependencies"]["test"]))
    assert "chromium clang-format" in r.stdout.splitlines()[0]
