"""The one-line compile notice: on a terminal only, once per process, only before a compile."""

import io

from flightopt.allocation.compiled import _notice


class _Kernel:
    signatures = ()  # never compiled in this process, and no disk cache (no _cache attribute)


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_notice_only_on_a_terminal_and_once(monkeypatch):
    monkeypatch.setattr(_notice, "_SAID", [])
    pipe = io.StringIO()
    monkeypatch.setattr("sys.stderr", pipe)
    _notice.announce(_Kernel())
    assert pipe.getvalue() == ""
    tty = _Terminal()
    monkeypatch.setattr("sys.stderr", tty)
    _notice.announce(_Kernel())
    _notice.announce(_Kernel())
    assert tty.getvalue().count("compiling allocation kernels") == 1


def test_no_notice_when_compiled(monkeypatch):
    monkeypatch.setattr(_notice, "_SAID", [])
    tty = _Terminal()
    monkeypatch.setattr("sys.stderr", tty)
    compiled = type("K", (), {"signatures": ("float64(float64)",)})()
    _notice.announce(compiled)
    assert tty.getvalue() == ""
