"""Thesis ch. 7: the small allocation examples 7.1-7.6 and the attainable moment sets."""

import numpy as np

from ..allocation import cgi_alloc, daisy_chain_alloc, dir_alloc, l1_alloc, sls_alloc
from ..allocation.attainable import volume_ratio
from ..data import load_admire, load_f18
from . import item

_B = [[2.0, 1.0]]
_BOX = ([-1.0, -1.0], [1.0, 1.0])


@item("examples7", "Solutions of thesis Examples 7.1-7.6 (B = [2 1]): the unique v = 3 solution, "
      "l1/l2, direct, daisy, CGI")
def examples7():
    return {
        "ex7_1": sls_alloc(_B, [3.0], *_BOX).u,
        "l1": l1_alloc(_B, [1.0], *_BOX).u,
        "l2": sls_alloc(_B, [1.0], *_BOX).u,
        "direct": dir_alloc(_B, [1.0], *_BOX).u,
        "daisy": daisy_chain_alloc(_B, [1.0], *_BOX, groups=[[0], [1]]).u,
        "cgi_7_5": cgi_alloc(_B, [3.5], [0.0, 0.0], [1.0, 2.0]).u,
        "cgi_7_6": cgi_alloc(_B, [3.5], [0.0, 1.0], [1.0, 2.0]).u,
    }


@item("ams", "Share of the attainable moment set reached by u = pinv(B) v (ADMIRE, F-18)")
def ams():
    out = {}
    for data in (load_admire(), load_f18()):
        out[f"{data.name}_ratio"] = volume_ratio(data.B, data.plim[:, 0], data.plim[:, 1],
                                                 np.linalg.pinv(data.B))
    return out
