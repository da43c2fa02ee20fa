"""Study definitions: TOML parsing and its errors, the configuration hash, the sweep."""

import math
import tomllib

import numpy as np
import pytest
from scipy.stats import qmc

from flightopt.aircraft import trim
from flightopt.aircraft.linearize import linearize
from flightopt.clearance.evaluate import evaluate_case, plant_parameters
from flightopt.clearance.study import parse_study, quick_study, sweep_cases
from flightopt.exceptions import InvalidValueError

SMALL = """
name = "small"
evaluation = "airframe"
duration = 1.0
[envelope]
mach = [0.5, 0.8]
altitude = [1000.0]
[uncertainty]
samples = 3
dCm_alpha = [-0.02, 0.02]
dxcg = [-0.1, 0.1]
[[failures]]
name = "none"
[[manoeuvres]]
name = "pitch pulse"
kind = "pulse"
pitch_deg = -1.0
width = 0.3
[criteria.aoa_exceedance]
limit = 20.0
"""


def small(**changes):
    data = tomllib.loads(SMALL)
    data.update(changes)
    return parse_study(data)


def test_quick_study_is_small_and_inside_the_envelope():
    s = quick_study()
    total = s.n_sweep + s.search.population * s.search.maxiter + s.search.resimulate
    assert total <= 200
    assert all(0 < m <= 1.2 and 0 < h <= 6000 for m, h in s.envelope)


def test_sweep_is_a_fixed_halton_sample_of_the_box():
    s = small()
    cases = sweep_cases(s)
    assert len(cases) == s.n_sweep == 2 * 3
    unit = qmc.Halton(2, scramble=True, seed=s.seed).random(3)
    assert np.array([c["unit"] for c in cases[:3]]) == pytest.approx(unit)
    assert [c["dxcg"] for c in cases[:3]] == pytest.approx(-0.1 + 0.2 * unit[:, 1])
    assert [c["case_id"] for c in cases] == [f"s{i:06d}" for i in range(6)]
    assert sweep_cases(s) == cases


def test_config_hash_follows_the_configuration():
    assert small().config_hash() == small().config_hash()
    assert small(seed=2).config_hash() != small().config_hash()
    assert small().criteria["aoa_exceedance"].limit == 20.0


@pytest.mark.parametrize("change, match", [
    ({"evaluation": "magic"}, "evaluation"),
    ({"envelope": {"mach": [1.5], "altitude": [1000.0]}}, "outside ADMIRE's envelope"),
    ({"uncertainty": {"dCm_beta": [0, 1]}}, "unknown parameter"),
    ({"uncertainty": {"dxcg": [0.1, -0.1]}}, "low"),
    ({"failures": [{"name": "h", "kind": "hardover", "surface": "droe"}]}, "needs position"),
    ({"manoeuvres": []}, "manoeuvres"),
    ({"criteria": {"aoa_exceedance": {"limit": -1}}}, "> 0"),
    ({"colour": 1}, "unknown key"),
])
def test_bad_studies_are_refused(change, match):
    with pytest.raises(InvalidValueError, match=match):
        small(**change)


def test_airframe_case_matches_a_direct_computation():
    """The eigenvalue criterion is the time to double of the uncertain airframe's linearisation,
    the α criterion the largest α of its simulation; recomputed here from flightopt.aircraft."""
    s = small()
    case = sweep_cases(s)[1]
    row, sim = evaluate_case(s, case, history=True)
    params = plant_parameters(s, case)
    assert params.xcg == pytest.approx(case["dxcg"])
    A = linearize(trim(case["mach"], case["altitude"], params=params)).A
    keep = [0, 1, 2, 3, 4, 5, 7, 8]
    lam = np.linalg.eigvals(A[np.ix_(keep, keep)])
    assert row["eigenvalue"] == pytest.approx(math.log(2) / lam.real.max(), rel=1e-9)
    assert row["aoa_exceedance"] == pytest.approx(np.degrees(sim["alpha"].max()))
    assert row["aoa_exceedance_pass"] == (row["aoa_exceedance"] <= 20.0)
    assert math.isnan(row["stability_margin"]) and row["stability_margin_pass"] is None
    assert row["passed"] == (row["status"] == "ok" and row["aoa_exceedance"] <= 20.0
                             and row["eigenvalue"] >= 1.0 and row["nz_exceedance"] <= 1.0
                             and row["saturation_time"] <= 1.0)
