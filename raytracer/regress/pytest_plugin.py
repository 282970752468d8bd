"""pytest plugin (registered by rt's `pytest11` entry point): adds `--update-refs`, which
lets assert_image_matches rewrite references that are missing or no longer match."""
from __future__ import annotations


def pytest_addoption(parser):
    parser.getgroup("rt").addoption(
        "--update-refs", action="store_true", default=False,
        help="rt golden images: write missing or mismatching references instead of failing")


def pytest_configure(config):
    # deferred: pytest loads this plugin in every run in the environment; rt's modules only
    # when the run is configured
    from raytracer.regress import golden
    golden.UPDATE_REFS = bool(config.getoption("--update-refs"))
