"""Results on disk: a study folder with its manifest and one Parquet file per batch.

Layout of ``--out DIR``::

    DIR/study.json                 manifest: {"schema": 1, "config_hash", "config", "versions"}
    DIR/results/batch-000007.parquet   the rows of batch 7 (written whole, then renamed)
    DIR/report.md, DIR/figures/    the report (:mod:`.report`)
    DIR/histories/<case_id>.json   time histories of the re-simulated worst cases

Row schema (one row per evaluated case; documented in ``docs/clearance.md``): ``case_id``,
``phase``, ``cell``, ``mach``, ``altitude``, ``failure``, ``manoeuvre``, ``unit`` (the point of
the unit cube), one float column per uncertainty parameter, per criterion its value and
``<name>_pass`` (nullable bool), ``score``, ``passed``, ``status``, ``message``, ``seconds``,
``batch_id``, ``worker`` and the software versions.
"""

import json
import os
import platform
from pathlib import Path

from ..exceptions import InvalidValueError
from .evaluate import CRITERION_NAMES

__all__ = ["SCHEMA_VERSION", "versions", "row_schema", "StudyStore"]

SCHEMA_VERSION = 1
_VERSION_COLUMNS = ("flightopt_version", "python_version", "numpy_version", "scipy_version",
                    "dask_version", "pyarrow_version")


def versions():
    """Versions of the software that computes the rows, {column: version}."""
    import dask
    import numpy
    import pyarrow
    import scipy

    from .. import __version__

    return dict(flightopt_version=__version__, python_version=platform.python_version(),
                numpy_version=numpy.__version__, scipy_version=scipy.__version__,
                dask_version=dask.__version__, pyarrow_version=pyarrow.__version__)


def row_schema(study):
    """The :class:`pyarrow.Schema` of a study's rows."""
    import pyarrow as pa

    fields = [("case_id", pa.string()), ("phase", pa.string()), ("cell", pa.int32()),
              ("mach", pa.float64()), ("altitude", pa.float64()), ("failure", pa.string()),
              ("manoeuvre", pa.string()), ("unit", pa.list_(pa.float64()))]
    fields += [(name, pa.float64()) for name, _, _ in study.uncertainty]
    for name in CRITERION_NAMES:
        fields += [(name, pa.float64()), (f"{name}_pass", pa.bool_())]
    fields += [("score", pa.float64()), ("passed", pa.bool_()), ("status", pa.string()),
               ("message", pa.string()), ("seconds", pa.float64()), ("batch_id", pa.int32()),
               ("worker", pa.string())]
    fields += [(name, pa.string()) for name in _VERSION_COLUMNS]
    return pa.schema(fields)


class StudyStore:
    """A study folder (see the module docstring).

    Parameters
    ----------
    out : path
        The folder.
    study : Study
    resume : bool
        Continue the study already in ``out`` (its configuration hash must match); without it
        a folder that holds a study is refused.

    Raises
    ------
    InvalidValueError
        ``out`` holds a study and ``resume`` is False; ``resume`` with a different
        configuration hash; ``out`` exists and is not a folder.
    """

    def __init__(self, out, study, resume=False):
        self.out = Path(out)
        self.study = study
        self.manifest = self.out / "study.json"
        self.results = self.out / "results"
        if self.out.exists() and not self.out.is_dir():
            raise InvalidValueError(f"--out {self.out}: exists and is not a folder")
        has_study = self.manifest.exists() or (self.results.exists() and any(self.results.iterdir()))
        if has_study and not resume:
            raise InvalidValueError(f"--out {self.out} already holds a study: pass --resume to "
                                    "continue it, or choose another folder")
        if self.out.exists() and not has_study and not resume and any(self.out.iterdir()):
            raise InvalidValueError(f"--out {self.out} is not empty")
        if resume and self.manifest.exists():
            stored = json.loads(self.manifest.read_text(encoding="utf-8"))
            if stored.get("config_hash") != study.config_hash():
                raise InvalidValueError(
                    f"--resume: the study in {self.out} has configuration hash "
                    f"{stored.get('config_hash', '?')[:12]}, this study {study.config_hash()[:12]}:"
                    " they differ, so it cannot be resumed"
                )

    def create(self):
        """Write the manifest (first run) and the results folder."""
        self.results.mkdir(parents=True, exist_ok=True)
        if not self.manifest.exists():
            data = dict(schema=SCHEMA_VERSION, config_hash=self.study.config_hash(),
                        config=self.study.config(), versions=versions())
            _atomic_write(self.manifest, json.dumps(data, indent=1).encode())

    def batch_files(self):
        """The Parquet files written so far, sorted."""
        return sorted(self.results.glob("batch-*.parquet")) if self.results.exists() else []

    def next_batch_id(self):
        """One more than the largest batch id on disk (0 for none)."""
        ids = [int(p.stem.split("-")[1]) for p in self.batch_files()]
        return max(ids) + 1 if ids else 0

    def write_batch(self, batch_id, rows):
        """Write one batch's rows as ``results/batch-<id>.parquet`` (atomically)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        schema = row_schema(self.study)
        table = pa.Table.from_pylist([{k: r.get(k) for k in schema.names} for r in rows],
                                     schema=schema)
        path = self.results / f"batch-{batch_id:06d}.parquet"
        tmp = path.with_suffix(".parquet.tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, path)
        return path

    def rows(self):
        """Every stored row (list of dict), in file order."""
        import pyarrow.parquet as pq

        out = []
        for path in self.batch_files():
            out += pq.read_table(path).to_pylist()
        return out


def _atomic_write(path, data):
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
