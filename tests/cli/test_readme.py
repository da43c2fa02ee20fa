"""The README's Quick start prints exactly what the README says it prints."""

import contextlib
import io
import re
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"


def test_quick_start_output_is_as_printed_in_the_readme():
    text = README.read_text(encoding="utf-8").split("## Quick start", 1)[1]
    code, expected = re.findall(r"```(?:python|text)\n(.*?)```", text, flags=re.S)[:2]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md (Quick start)", "exec"), {})
    assert out.getvalue() == expected
