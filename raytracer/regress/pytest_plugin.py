"""rt's pytest plugin: adds `--update-refs`, which lets assert_image_matches rewrite
references that are missing or no longer match. A project loads it in its top-level
conftest.py:

    pytest_plugins = ["raytracer.regress.pytest_plugin"]

(or with `-p raytracer.regress.pytest_plugin`). rt declares no `pytest11` entry point on
purpose: pytest marks every top-level module of a distribution that has one for assertion
rewriting, and in an editable install that is scikit-build-core's import hook
(_editable_skbc_rt_raytracer), imported at start-up by its .pth file, so every pytest run in
the environment warned `PytestAssertRewriteWarning: Module already imported so cannot be
rewritten`. Loaded by name, only this module is marked, before it is imported."""
from __future__ import annotations


def pytest_addoption(parser):
    parser.getgroup("rt").addoption(
        "--update-refs", action="store_true", default=False,
        help="rt golden images: write missing or mismatching references instead of failing")


def pytest_configure(config):
    # deferred: the option is added before anything of rt is needed; golden loads numpy
    from raytracer.regress import golden
    golden.UPDATE_REFS = bool(config.getoption("--update-refs"))
    golden.PLUGIN_LOADED = True
