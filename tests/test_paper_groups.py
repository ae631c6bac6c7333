"""Regression tests of the paper's comparison groups A, B and C (issue #3).

On the payload-only plant (the first level alone, driven by F_d and M_d) the paper's settings are
used unchanged, with the estimates bounded as Fig. 3's caption describes (bound: hard). On the full
PyBullet cable plant the scenarios paper_group_X_cable.yaml carry the deviations the cable plant
needs (their headers and docs/reproduction.md list them). Full 20 s runs: the conditions are about
whole trajectories, and shortening them would hide group C's moment, which starts at t = 5 s.
"""

import pytest

from sandbox.api import simulate
from tests.conftest import SCENARIOS


def compare(group: str, plant: str, scenario: str = "paper_group_{}.yaml"):
    out = {}
    for controller in ("baseline", "adaptive_neuro"):
        result, runner = simulate(SCENARIOS / scenario.format(group), controller=controller,
                                  overrides={"plant.type": plant})
        out[controller] = (result, runner.log.channels())
    return out


def ratio(runs, key):
    base, adaptive = runs["baseline"][0], runs["adaptive_neuro"][0]
    if base.status.value != "completed":
        return 0.0  # a baseline that diverges counts as a ratio met (issue #3)
    return adaptive.metrics[key] / base.metrics[key]


@pytest.fixture(scope="module", params=["a", "b", "c"])
def payload_only(request):
    return request.param, compare(request.param, "payload_only")


def test_payload_only_adaptive_neuro_is_stable(payload_only):
    group, runs = payload_only
    result, ch = runs["adaptive_neuro"]
    assert result.status.value == "completed", result.reason
    # Fig. 3: the estimates stay at or below the preset maxima m0 <= 6 kg, J0 <= diag(0.75, 0.75, 1).
    assert ch["m_bar"].max() <= 6.0 + 1e-12
    assert (ch["J_bar"].max(axis=0) <= [0.75 + 1e-12, 0.75 + 1e-12, 1.0 + 1e-12]).all()


def test_payload_only_ratios_against_the_baseline(payload_only):
    group, runs = payload_only
    if group == "a":  # adaptation must not hurt the matched case
        assert ratio(runs, "pos_rms_m") <= 1.3 and ratio(runs, "att_rms_deg") <= 1.3
    elif group == "b":  # mass mismatch and the strong force: position
        assert ratio(runs, "pos_rms_m") <= 0.5
    else:  # mass and inertia mismatch and the strong moment: attitude
        assert ratio(runs, "att_rms_deg") <= 0.5


@pytest.fixture(scope="module", params=["a", "b", "c"])
def cable_plant(request):
    return request.param, compare(request.param, "pybullet", "paper_group_{}_cable.yaml")


def test_cable_plant_both_controllers_stable_with_taut_cables(cable_plant):
    group, runs = cable_plant
    for controller, (result, ch) in runs.items():
        assert result.status.value == "completed", f"{controller}: {result.reason}"
        assert ch["tension"].min() > 0.0, controller  # a rod in compression is not a cable
    ch = runs["adaptive_neuro"][1]
    assert ch["m_bar"].max() <= 6.0 + 1e-12  # Fig. 3's bounds
    assert (ch["J_bar"].max(axis=0) <= [0.75 + 1e-12, 0.75 + 1e-12, 1.0 + 1e-12]).all()


def test_cable_plant_ratios_against_the_baseline(cable_plant):
    group, runs = cable_plant
    assert runs["baseline"][0].status.value == "completed"  # here a ratio must be earned, not given
    if group == "a":
        assert ratio(runs, "pos_rms_m") <= 1.3 and ratio(runs, "att_rms_deg") <= 1.3
    elif group == "b":
        assert ratio(runs, "pos_rms_m") <= 0.5
    else:
        assert ratio(runs, "att_rms_deg") <= 0.5
