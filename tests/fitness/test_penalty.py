from __future__ import annotations

import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest

from ga_nas.config.ga import FitnessConfig
from ga_nas.encoding import Architecture, GenomeLayout
from ga_nas.fitness import (
    ComplexityLimits,
    FitnessFunction,
    PenaltyFactors,
    complexity_bonus,
    fitness_from_validation,
    penalised_fitness,
)

TABLE_NET = Architecture(["in1", "in3"], ["mu"], [6, 4], ["tanh", "logistic"])  # Table 4.2's network
TABLE_LIMITS = ComplexityLimits(in_max=3, hidden_max=(7, 7))


def test_eq_4_14_on_hand_computed_numbers():
    # acc = 0.8, in = 2/3, hn1 = 6/7, hn2 = 4/7, INI = 0.1, HNI1 = 0.05, HNI2 = 0.1:
    # bonus = 0.1/3 + 0.05/7 + 0.1*3/7 = 1/30 + 1/20 = 1/12, so F = 0.8 * 13/12 = 13/15.
    exact = Fraction(8, 10) * (
        1
        + Fraction(1, 10) * (1 - Fraction(2, 3))
        + Fraction(5, 100) * (1 - Fraction(6, 7))
        + Fraction(1, 10) * (1 - Fraction(4, 7))
    )
    assert exact == Fraction(13, 15)
    factors = PenaltyFactors(input=0.1, hidden=(0.05, 0.1))
    assert complexity_bonus(TABLE_NET, TABLE_LIMITS, factors) == pytest.approx(1 / 12, rel=1e-15)
    assert penalised_fitness(0.8, TABLE_NET, TABLE_LIMITS, factors) == pytest.approx(13 / 15, rel=1e-15)


def test_thesis_run_factors_reward_the_smaller_network():
    # Sec. 5.4.5: INI = 0, HNI1 = 0.05, HNI2 = 0.1, at most 16 and 8 hidden nodes.
    factors = PenaltyFactors.from_config(FitnessConfig())
    limits = ComplexityLimits(3, (16, 8))
    big = Architecture(["a", "b", "c"], ["y"], [16, 8], ["tanh", "tanh"])
    one_layer = Architecture(["a", "b", "c"], ["y"], [8], ["tanh"])
    linear = Architecture(["a"], ["y"])
    assert complexity_bonus(big, limits, factors) == 0.0
    assert complexity_bonus(one_layer, limits, factors) == pytest.approx(0.05 * 0.5 + 0.1)
    assert complexity_bonus(linear, limits, factors) == pytest.approx(0.15)  # INI = 0: inputs are free


def test_a_zero_maximum_contributes_nothing():
    factors = PenaltyFactors(input=0.3, hidden=(0.05, 0.1))
    net = Architecture(["a"], ["y"], [5], ["tanh"])
    with_second = complexity_bonus(net, ComplexityLimits(1, (10, 4)), factors)
    without_second = complexity_bonus(net, ComplexityLimits(1, (10, 0)), factors)
    assert with_second == pytest.approx(0.05 * 0.5 + 0.1)
    assert without_second == pytest.approx(0.05 * 0.5)  # as if HNI2 were 0; in = in_max gives 0 too


def test_limits_come_from_the_layout():
    layout = GenomeLayout(["Fy", "Mz", "Fz"], ["mu"], hidden=[(0, 0), (0, 8)])
    assert ComplexityLimits.from_layout(layout) == ComplexityLimits(3, (0, 0))


def test_fitness_function_from_validation_figures():
    layout = GenomeLayout(["in1", "in2", "in3"], ["mu"], hidden=[(0, 7), (0, 7)])
    config = FitnessConfig(accuracy="inverse_nrmse", INI=0.1, HNI1=0.05, HNI2=0.1)
    # NRMSE = 0.25 -> acc = 1 / 1.25 = 0.8: the hand-computed case above.
    score = fitness_from_validation(config, layout, TABLE_NET, [0.5], [2.0])
    assert score.accuracy == pytest.approx(0.8)
    assert score.bonus == pytest.approx(1 / 12)
    assert score.fitness == pytest.approx(13 / 15)
    assert score.nrmse == (0.25,)
    assert FitnessFunction.from_config(config, layout)(TABLE_NET, [0.5], [2.0]) == score.fitness
    json.dumps(score.to_dict())


def test_a_diverged_network_has_fitness_zero_and_a_json_score():
    layout = GenomeLayout(["a"], ["y", "z"])
    score = fitness_from_validation(
        FitnessConfig(), layout, Architecture(["a"], ["y", "z"]), [float("nan"), 1], [1, 1]
    )
    assert score.fitness == 0.0
    assert json.loads(json.dumps(score.to_dict()))["nrmse"] == [None, 1.0]


def test_networks_outside_the_limits_are_refused():
    factors = PenaltyFactors(0.0, (0.05, 0.1))
    with pytest.raises(ValueError, match="exceeds the limits"):
        complexity_bonus(Architecture(["a"], ["y"], [9], ["tanh"]), ComplexityLimits(1, (8, 8)), factors)
    with pytest.raises(ValueError, match="more hidden layers"):
        complexity_bonus(
            Architecture(["a"], ["y"], [1, 1, 1], ["tanh"] * 3), ComplexityLimits(1, (8, 8)), factors
        )
    with pytest.raises(ValueError, match=">= 0"):
        PenaltyFactors(-0.1, (0.0, 0.0))


def test_fitness_package_does_not_import_torch():
    code = "import sys, ga_nas.fitness; print('torch' in sys.modules)"
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root)
    assert out.stdout.strip() == "False"
