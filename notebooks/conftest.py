"""pytest's collection of the notebooks (``--nbmake``).

``tests/notebooks/test_inline_figures.py`` executes the notebooks of :data:`collect_ignore` in
full (every cell, failing on the first error, as nbmake does) and then checks their figures, so
nbmake does not execute them a second time: each notebook runs once in the README's test
command (that test checks that the two lists agree).
"""

collect_ignore = ["01_l2_allocation.ipynb", "09_admire.ipynb"]
