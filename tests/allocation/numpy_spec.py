"""The readable NumPy implementations (``engine="numpy"``) under the public names: the
specification the compiled kernels -- the default engine -- are tested against."""

from functools import partial

import flightopt.allocation as _fa

wls_alloc = partial(_fa.wls_alloc, engine="numpy")
sls_alloc = partial(_fa.sls_alloc, engine="numpy")
mls_alloc = partial(_fa.mls_alloc, engine="numpy")
cgi_alloc = partial(_fa.cgi_alloc, engine="numpy")
fxp_alloc = partial(_fa.fxp_alloc, engine="numpy")
simulate_allocation = partial(_fa.simulate_allocation, engine="numpy")
simulate_dynamic_allocation = partial(_fa.simulate_dynamic_allocation, engine="numpy")
