"""Regression tests of the paper's comparison groups A, B and C.

On the payload-only plant (the first level alone, driven by F_d and M_d) the paper's settings are
used unchanged (scenarios/paper_group_X.yaml: grid centres, eta = 0.01, no dead zone), with the
estimates bounded as Fig. 3's caption describes (bound: hard). On the full PyBullet cable plant
scenarios/paper_group_X_cable.yaml fly on the controller's default settings (plus kR0 = 80 in C);
docs/results/reproduction.md lists every deviation and gives the numbers these bounds come from. Full 20 s
runs: the conditions are about whole trajectories, and shortening them would hide group C's
moment, which starts at t = 5 s.
"""

import pytest

from sandbox.api import simulate
from tests.support.paths import SCENARIOS


def compare(group: str, plant: str, scenario: str = "paper_group_{}.yaml"):
    out = {}
    for controller in ("baseline", "adaptive_neuro"):
        result, runner = simulate(SCENARIOS / scenario.format(group), controller=controller,
                                  overrides={"plant.type": plant})
        out[controller] = (result, runner.log.channels())
    return out


def ratio(runs, key):
    """adaptive / baseline of a metric; both runs must have completed (a ratio is earned, never given)."""
    base, adaptive = runs["baseline"][0], runs["adaptive_neuro"][0]
    assert base.status.value == "completed", f"baseline: {base.reason}"
    assert adaptive.status.value == "completed", f"adaptive_neuro: {adaptive.reason}"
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
    else:
        # C: the baseline's restoring moment, at most J0' kR0 ~ 2.5 N m, cannot hold the 10 N m
        # disturbance, and the payload turns over soon after it starts at 5 s; the adaptive-neuro
        # control tracks the +-15 deg yaw profile to within a small fraction of its amplitude
        # (measured 0.81 deg RMS; 2 deg is 13 % of the amplitude).
        base, adaptive = runs["baseline"][0], runs["adaptive_neuro"][0]
        assert base.status.value == "diverged" and 5.0 < base.t_end < 8.0, (base.status, base.t_end)
        assert "attitude" in base.reason
        assert adaptive.status.value == "completed" and adaptive.metrics["att_rms_deg"] <= 2.0


@pytest.fixture(scope="module", params=["a", "b", "c"])
def cable_plant(request):
    return request.param, compare(request.param, "pybullet", "paper_group_{}_cable.yaml")


def test_cable_plant_both_controllers_stable_with_taut_cables(cable_plant):
    group, runs = cable_plant
    for controller, (result, ch) in runs.items():
        assert result.status.value == "completed", f"{controller}: {result.reason}"
        assert ch["tension"].min() > 0.0, controller  # a rod in compression is not a cable
        # no quadrotor past 60 deg (the lower level's margin)
        assert result.metrics["tilt_max_deg"] <= 60.0, (controller, result.metrics["tilt_max_deg"])
    ch = runs["adaptive_neuro"][1]
    assert ch["m_bar"].max() <= 6.0 + 1e-12  # Fig. 3's bounds
    assert (ch["J_bar"].max(axis=0) <= [0.75 + 1e-12, 0.75 + 1e-12, 1.0 + 1e-12]).all()


def test_cable_plant_ratios_against_the_baseline(cable_plant):
    group, runs = cable_plant
    if group == "a":  # matched model: adaptation must not cost more than 10 %
        assert ratio(runs, "pos_rms_m") <= 1.1 and ratio(runs, "att_rms_deg") <= 1.1
    elif group == "b":
        assert ratio(runs, "pos_rms_m") <= 0.5
    else:
        assert ratio(runs, "att_rms_deg") <= 0.5


NO_NETWORKS = {"controller.networks.translational": False, "controller.networks.rotational": False}
B_SEEDS = range(1, 7)  # seeds other than the scenario's 12: group B's outcome depends on them


@pytest.fixture(scope="module")
def without_networks():
    """The ablation's 'estimate laws only' column (docs/results/reproduction.md): both network families
    off, A and C at the scenario seed."""
    out = {}
    for group in "ac":
        result, _ = simulate(SCENARIOS / f"paper_group_{group}_cable.yaml", controller="adaptive_neuro",
                             overrides=NO_NETWORKS)
        assert result.status.value == "completed", f"{group}: {result.reason}"
        out[group] = result.metrics
    return out


def test_ablation_what_the_networks_buy_in_a_and_c(cable_plant, without_networks):
    """What docs/results/reproduction.md says of the networks: in A they change the position error by less
    than 5 %; in C they take at least 10 % off the attitude error."""
    group, runs = cable_plant
    if group == "b":
        return  # B over seeds: the next test
    full, no_nets = runs["adaptive_neuro"][0].metrics, without_networks[group]
    if group == "a":
        assert abs(full["pos_rms_m"] / no_nets["pos_rms_m"] - 1.0) < 0.05
    else:
        assert full["att_rms_deg"] <= 0.9 * no_nets["att_rms_deg"]


def test_group_b_on_seeds_1_to_6_the_adaptive_control_completes_under_0_3_of_the_baseline():
    """Group B over seeds 1-6 on the default settings (one shared mass estimate, the adaptation gate):
    both controllers complete every seed, and the adaptive-neuro control's position RMS is at most
    0.3 of the baseline's on each (docs/results/reproduction.md)."""
    for seed in B_SEEDS:
        runs = {c: (simulate(SCENARIOS / "paper_group_b_cable.yaml", controller=c, seed=seed)[0], None)
                for c in ("baseline", "adaptive_neuro")}
        assert ratio(runs, "pos_rms_m") <= 0.3, seed
