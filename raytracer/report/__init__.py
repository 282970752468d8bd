"""The batch report: one self-contained static HTML contact sheet."""
from raytracer.report.html import write_report

__all__ = ["write_report"]
