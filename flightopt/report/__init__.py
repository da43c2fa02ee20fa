"""The HTML report (``flightopt report``): one offline page showing what flightopt proved,
cross-validated and reproduced, with plots.

The page is built from stored JSON results (``--json`` outputs of the commands), typesets claim
statements as MathML, and keeps its images in ``DIR/assets/``: no script, no network.
"""

from .build import SOURCES, build_report, load_results

__all__ = ["SOURCES", "build_report", "load_results"]
