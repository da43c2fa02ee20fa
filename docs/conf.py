"""Sphinx configuration of flightopt's API reference (``sphinx-build -W docs docs/_build``)."""

import importlib.metadata

project = "flightopt"
release = importlib.metadata.version("flightopt")
extensions = ["sphinx.ext.autodoc", "numpydoc"]
source_suffix = {".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build"]
numpydoc_show_class_members = False
numpydoc_validation_checks = set()
html_theme = "alabaster"
