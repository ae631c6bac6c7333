"""Regression tests of the paper's comparison groups A, B and C (issue #3).

On the payload-only plant (the first level alone, driven by F_d and M_d) the paper's settings are
used unchanged, with the estimates bounded as Fig. 3's caption describes (bound: hard). Full 20 s
runs: the conditions are about whole trajectories, and shortening them would hide group C's
moment, which starts at t = 5 s.
"""

import pytest

from sandbox.api import simulate
from tests.conftest import SCENARIOS


def compare(group: str, plant: str):
    out = {}
    for controller in ("baseline", "adaptive_neuro"):
        result, runner = simulate(SCENARIOS / f"paper_group_{group}.yaml", controller=controller,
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
