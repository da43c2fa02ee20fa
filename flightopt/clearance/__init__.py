"""Clearance of the flight control system over the envelope and its uncertainties, on Dask.

A study (:mod:`.study`, a TOML file) is the product of envelope points × uncertainties ×
failure cases × manoeuvres. Each case is flown (:mod:`.evaluate`) and judged by criteria named
after GARTEUR FM-AG11's (:mod:`.criteria`, :mod:`.margins`); a low-discrepancy sweep is followed
by a differential-evolution worst-case search and a re-simulation of the worst cases
(:mod:`.run`), executed in batches on a Dask cluster (:mod:`.execution`), stored as Parquet
(:mod:`.store`) and reported in Markdown (:mod:`.report`). Needs the ``[clearance]`` extra
(``dask[distributed]``, ``pyarrow``) to run; the study and criteria import without it.

Typical use::

    from flightopt.clearance import quick_study, make_client, run_study, write_report
    client = make_client(workers=2)
    result = run_study(quick_study(), "study", client)
    write_report(result, "study")
"""

from .criteria import CRITERIA, Criterion
from .execution import close_client, make_client, require_extra
from .report import summary, write_report
from .run import ClearanceResult, run_study
from .study import Study, load_study, parse_study, quick_study, sweep_cases

__all__ = ["CRITERIA", "Criterion", "Study", "load_study", "parse_study", "quick_study",
           "sweep_cases", "make_client", "close_client", "require_extra", "run_study",
           "ClearanceResult", "summary", "write_report"]
