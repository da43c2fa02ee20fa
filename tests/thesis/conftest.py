import pytest


@pytest.fixture(scope="session")
def f18_comparison():
    """The F-18 comparison of §8.5 (``compare_f18(repeats=1)``: one run per row, the times are
    not checked), computed once per test process for test_comparison's table and the table8
    numbers of test_printed_numbers."""
    from flightopt.allocation.comparison import compare_f18

    return compare_f18(repeats=1)
