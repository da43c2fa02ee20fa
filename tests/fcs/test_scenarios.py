"""Each scenario against what the thesis's text says its figure shows (issue 16, Done means).

The thesis prints no amplitudes; the commands are those of flightopt.fcs.scenarios, chosen
before looking at the outcomes they are tested for. Claims the model does not reproduce are
strict xfails naming the measured value (docs/fcs.md), so that a change is noticed.
"""

import numpy as np
import pytest

from flightopt.exceptions import ArgumentTypeError
from flightopt.fcs import design_flight, fly, scenarios
from flightopt.fcs.scenarios import NOT_REPRODUCIBLE, run_scenario, scenario_names
from flightopt.thesis import reproduce
from flightopt.units import deg2rad

pytestmark = pytest.mark.slow

_CACHE = {}


def runs(name):
    if name not in _CACHE:
        _CACHE[name] = run_scenario(name)
    return _CACHE[name]


def design_runs(name):
    """The runs of scenario ``name`` flown on the design loop (moments realised exactly)."""
    return {lab: design_flight(mach, alt, commands, duration, **options)
            for lab, (mach, alt, commands, duration, options) in scenarios._lookup(name)().items()}


def rise_time(run, fraction=0.9):
    """First time α − α0 reaches ``fraction`` of the commanded step."""
    a = run["alpha"] - run.trim.alpha
    target = run.commands["alpha"][-1] - run.trim.alpha
    return float(run.t[np.argmax(a >= fraction * target)])


def overshoot(run):
    a = run["alpha"] - run.trim.alpha
    target = run.commands["alpha"][-1] - run.trim.alpha
    return float(a.max() / target - 1.0)


def test_every_scenario_is_listed_with_its_runs():
    assert set(scenario_names()) >= {"fig4.11", "fig4.12", "fig9.4", "fig9.5", "fig9.7",
                                     "fig9.8", "fig11.2", "fig11.3", "fig11.4", "fig11.5",
                                     "fig11.6", "fig11.7"}
    assert "fig9.6" in NOT_REPRODUCIBLE


def test_fig11_2_similar_responses_at_three_flight_cases():
    res = runs("fig11.2")
    ref = res["M0.5_1000m"]
    for label in ("M0.22_200m", "M0.8_5000m"):
        run = res[label]
        assert run.completed and run.tracks("alpha") and run.tracks("beta"), label
        da = (run["alpha"] - run.trim.alpha) - (ref["alpha"] - ref.trim.alpha)
        assert np.max(np.abs(da)) < deg2rad(1.0), label  # of a 5 deg step
        assert np.max(np.abs(run["p_w"] - ref["p_w"])) < deg2rad(0.15 * 45), label
        assert np.max(np.abs(run["beta"])) < deg2rad(1.0), label


def test_fig11_3_decoupling():
    res = runs("fig11.3")
    both, pitch, roll = res["both"], res["pitch"], res["roll"]
    assert np.max(np.abs(both["alpha"] - pitch["alpha"])) < deg2rad(0.5)
    assert np.max(np.abs(both["p_w"] - roll["p_w"])) < deg2rad(0.1 * 45)
    assert np.max(np.abs(roll["alpha"] - roll.trim.alpha)) < deg2rad(0.5)
    assert np.max(np.abs(pitch["p_w"])) < deg2rad(0.5)


def test_fig11_4_roll_after_notification():
    run = runs("fig11.4")["hardover"]
    assert run.completed
    np.testing.assert_allclose(run.surface_command["droe"][run.t >= 1.5], deg2rad(-30.0))
    # before detection: undesired roll motion
    early = (run.t > 1.0) & (run.t < 1.5)
    assert np.max(np.abs(run["p_w"][early])) > deg2rad(10.0)
    # after notification the remaining surfaces produce the demanded moments (hardover included)
    held = (run.t >= 2.0) & (run.t < 4.0)
    assert np.max(run["allocation_error"][held]) < 0.01  # rad/s^2 (WLS, gamma of (8.5))
    # the roll manoeuvre commanded at 4 s -- the response to that command, i.e. the difference
    # to the same failure flown without it (the integrator still rolls the aircraft back to the
    # bank of its reference model, -11.6 deg/s at 4 s, in both) -- follows its reference model
    # (11.3), p_w = p_w,ref / (0.4 s + 1), within 15 % of the command
    o = run.options
    quiet = fly(run.mach, run.altitude, {"alpha": [(0.0, run.trim.alpha)]}, float(run.t[-1]) + 0.02,
                failures=o.failures, notify_at=o.notify_at, ganging=o.ganging)
    assert quiet.completed and quiet.t.size == run.t.size
    k = run.t >= 4.0
    roll = run["p_w"] - quiet["p_w"]
    err = np.abs(roll - (run.reference_model["p_w"] - quiet.reference_model["p_w"]))[k]
    assert np.max(err) < 0.15 * deg2rad(60.0)


def test_fig11_5_alpha_rises_without_coupling_compensation():
    res = runs("fig11.5")
    k = (res["compensated"].t >= 2.0) & (res["compensated"].t < 4.5)
    rise = {lab: np.max((run["alpha"] - run.commands["alpha"])[k]) for lab, run in
            res.runs.items()}
    assert rise["uncompensated"] > deg2rad(1.0)
    assert rise["uncompensated"] > 5 * max(rise["compensated"], deg2rad(0.05))


def test_fig11_6_integral_action_removes_the_mass_error():
    res = runs("fig11.6")
    heavy, nominal = res["mass_plus30pct"], res["nominal"]
    assert heavy.trim.alpha > nominal.trim.alpha
    assert overshoot(heavy) > overshoot(nominal) + 0.05
    assert heavy.tracks("alpha")


def _check_fig11_7(res):
    nom, low, high = res["nominal"], res["efficiency_x0.67"], res["efficiency_x1.5"]
    assert rise_time(low, 0.5) < rise_time(nom, 0.5) < rise_time(high, 0.5)
    assert overshoot(low) < 0.1  # faster, not oscillatory
    # slower at 1.5, and p_w overshoots when the roll command returns to zero
    after = nom.t >= 5.0
    assert -high["p_w"][after].min() > 2 * max(-nom["p_w"][after].min(), deg2rad(0.05))


def test_fig11_7_efficiency_errors():
    _check_fig11_7(runs("fig11.7"))


def test_fig11_7_on_the_design_loop_alpha_overshoots_at_1_5():
    """Fig. 11.7's claims on the loop §11.2.1 designs for (flightopt.fcs.design_flight: the
    FCS with the moments it demands realised exactly, /1.5 or /0.67): ×0.67 faster and not
    oscillatory, ×1.5 slower and, by the integrator, overshooting in α (2.5 % at 2.7 s,
    nominal 0.5 %) and p_w. The flown FCS (above, and the strict xfail below) loses the α
    overshoot to the allocator's pitching-moment model error (docs/fcs.md)."""
    res = design_runs("fig11.7")
    assert all(run.completed for run in res.values())
    _check_fig11_7(res)
    assert overshoot(res["efficiency_x1.5"]) > overshoot(res["nominal"]) + 0.01


@pytest.mark.xfail(strict=True, reason="x1.5: alpha peaks 0.15 % above its command (at 10 s, "
                   "still rising) against 0.29 % nominal: the allocator's pitching-moment model "
                   "error (engine moment, ADMIRE's n_z/alpha-dot/q-dot terms; on the design loop "
                   "0.18 % vs 0.31 %, without it 2.5 % vs 0.5 %) needs a standing integrator "
                   "offset larger than the integral the slower rise stores, so alpha approaches "
                   "from below")
def test_fig11_7_alpha_overshoot_at_1_5():
    res = runs("fig11.7")
    assert overshoot(res["efficiency_x1.5"]) > overshoot(res["nominal"]) + 0.01


def test_table9_1_min_norm_drag_is_about_two_percent_higher():
    cd = reproduce("table9.1")
    assert set(cd) == {"dynamic", "static", "min_norm"}
    assert abs(cd["dynamic"] - cd["static"]) < 0.002 * cd["static"]
    increase = cd["min_norm"] / cd["static"] - 1.0
    assert 0.01 < increase < 0.04  # thesis: 0.01481 / 0.01452 - 1 = 2.0 %


def test_fig9_4_largest_undershoot_without_canards():
    res = runs("fig9.4")
    k = (res["dynamic"].t >= 1.0) & (res["dynamic"].t < 1.6)
    under = {lab: 1.0 - run["nz_pilot"][k].min() for lab, run in res.runs.items()}
    assert under["static"] > under["dynamic"]
    assert all(run.completed for run in res.runs.values())


def test_fig9_4_more_canard_less_undershoot():
    # Fig. 9.4's caption: using the canards for pitching moment reduces the undershoot; the
    # allocator that deflects them most just after the pitch command has the smallest one
    res = runs("fig9.4")
    k = (res["dynamic"].t >= 1.0) & (res["dynamic"].t < 1.6)
    early = (res["dynamic"].t > 1.0) & (res["dynamic"].t <= 1.2)
    under = {lab: 1.0 - run["nz_pilot"][k].min() for lab, run in res.runs.items()}
    canard = {lab: np.mean(run.surface_command["drc"][early] + run.surface_command["dlc"][early])
              for lab, run in res.runs.items()}
    assert min(under, key=under.get) == max(canard, key=canard.get)


@pytest.mark.xfail(strict=True, reason="with this FCS min ||u|| deflects the canards most just "
                   "after t = 1 s (2.2 deg at 1.02 s, dynamic 1.1 deg, negative from 1.08 s as "
                   "the law's pitch demand decays from its step peak) and has the smallest "
                   "n_z,pilot undershoot (0.172 g vs dynamic 0.219 g, static 0.246 g)")
def test_fig9_4_dynamic_allocation_smallest_undershoot():
    res = runs("fig9.4")
    k = (res["dynamic"].t >= 1.0) & (res["dynamic"].t < 1.6)
    under = {lab: 1.0 - run["nz_pilot"][k].min() for lab, run in res.runs.items()}
    assert under["dynamic"] < min(under["static"], under["min_norm"])


def test_fig4_11_high_alpha():
    res = runs("fig4.11")
    assert res["alpha_ref_20"].tracks("alpha")
    r40 = res["alpha_ref_40"]
    assert not r40.tracks("alpha")
    sat = r40.saturation()
    for s in ("drc", "droe", "drie"):
        assert sat[s]["position"] or sat[s]["rate"], s


def test_fig4_12_flight_path_saturations():
    run = runs("fig4.12")["gamma_ref_30"]
    sat = run.saturation()
    assert sat["drc"]["rate"] and sat["drie"]["position"]
    for s in run.series.values():
        assert np.all(np.isfinite(s))


@pytest.mark.xfail(strict=True, reason="ADMIRE 4.1, law (4.48) as printed, gamma_ref a step "
                   "(twice the nose-up authority; ramped over 0.5 s: 36.8 deg): alpha peaks "
                   "at 50.1 deg at 2.3 s (beta 1.8 deg: longitudinal, elevons on their nose-down "
                   "limit), the same with speed gain 0 or 1 (50.5, 49.7) or no integral action "
                   "(50.0); then the lateral axes depart (beta 24 deg, alpha 79 deg, dive); the "
                   "thesis prints a 36 deg peak, the design loop (moments realised exactly) "
                   "32.8 deg")
def test_fig4_12_alpha_peak_as_printed():
    run = runs("fig4.12")["gamma_ref_30"]
    assert deg2rad(30) <= run["alpha"].max() <= deg2rad(42)
    assert run.completed and np.max(np.abs(run["beta"])) < deg2rad(10)


def test_fig4_12_on_the_design_loop_alpha_peaks_as_printed():
    """The printed law (4.48), gains and integral action on the loop they are designed for (the
    pitching moment (4.49) realised exactly, flightopt.fcs.design_flight) on ADMIRE's rigid
    body: γ_ref = 30° is reached and α peaks at 32.8° at 2.0 s (thesis 36°; the flown FCS's
    50.1° is the moment generation, docs/fcs.md)."""
    run = design_runs("fig4.12")["gamma_ref_30"]
    assert run.completed
    assert deg2rad(30) <= run["alpha"].max() <= deg2rad(42)
    assert abs(run["gamma"][-1] - deg2rad(30)) < deg2rad(1.5)
    assert np.max(np.abs(run["beta"])) < deg2rad(0.1)


def test_design_flight_rejects_bad_input_before_flying():
    with pytest.raises(ArgumentTypeError, match="unknown option"):
        design_flight(0.5, 1000.0, {"alpha": [(0.0, 0.05)]}, 1.0, wrong=1)


def test_run_scenario_reports_progress_per_run(monkeypatch):
    from flightopt.fcs import scenarios

    flown = []
    monkeypatch.setattr(scenarios, "fly", lambda *a, **kw: flown.append(a) or object())
    calls = []
    res = run_scenario("fig11.3", progress=lambda done, total, label: calls.append((done, total)))
    n = len(res.runs)
    assert n == len(flown) == 3
    assert calls == [(i, n) for i in range(n + 1)]
