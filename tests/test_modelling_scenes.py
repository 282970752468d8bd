"""The modelling scenes (scenes/shapes.lua, scenes/csg.lua) and the modelling examples of
docs/gr-api.md. The scenes' references are compared by tests/test_scenes.py, with every
bundled scene (they are in its REF_SIZES); here: that a wrong CSG operation is caught by
that comparison, and that each documented example runs and has its image. How the
references were made and what was checked by eye: tests/refs/README.md."""
from __future__ import annotations

import pytest
from test_scenes import FLIP_THRESHOLD, REF_SIZES, REFS, SCENES, mean_flip, rt

MODELLING_SIZES = {name: REF_SIZES[name] for name in ("shapes", "csg")}


@pytest.mark.slow
def test_a_wrong_operation_is_far_from_the_reference(tmp_path):
    """csg.lua with its difference made a union: the carved cube turns solid."""
    text = (SCENES / "csg.lua").read_text()
    assert "gr.difference('difference', block, scoop)" in text
    wrong = tmp_path / "csg_union.lua"
    wrong.write_text(text.replace("gr.difference('difference', block, scoop)", "gr.union('difference', block, scoop)"))
    out = tmp_path / "wrong.png"
    rt(wrong, "--size", MODELLING_SIZES["csg"], "-o", out, "--asset-path", SCENES)
    assert mean_flip(REFS / "csg.png", out) > FLIP_THRESHOLD      # measured 0.023: one object in six


def _doc_examples():
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parent.parent / "docs" / "images" / "render_examples.py"
    spec = importlib.util.spec_from_file_location("render_examples", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


DOC = _doc_examples()


@pytest.mark.parametrize("name", sorted(DOC.examples()))
def test_doc_examples_run_and_have_their_image(name, tmp_path):
    """Every example in docs/gr-api.md and docs/media.md runs as written, and its image is there."""
    import re
    code = DOC.examples()[name]
    proc = DOC.render(name, code, tmp_path / "x.png", size="16x12")
    assert proc.returncode == 0, proc.stderr
    image = re.search(r"gr\.render\([^,]+,\s*'([^']+)'", code).group(1)
    assert (DOC.DOCS / "images" / image).is_file()
    assert any(f"](images/{image})" in (DOC.DOCS / page).read_text() for page in DOC.PAGES)
