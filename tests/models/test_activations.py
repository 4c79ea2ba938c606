"""The activation table (ga_nas.activations): the forms agree, the derivatives and ranges are right."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ga_nas.activations import ACTIVATION_TABLE, activation
from ga_nas.encoding import ACTIVATIONS
from ga_nas.estimator.forward import ACTIVATIONS as LEAN_ACTIVATIONS
from ga_nas.models.scaling import OUTPUT_RANGES

Z = np.linspace(-12.0, 12.0, 2001)


def test_one_table_for_every_activation_name():
    assert tuple(ACTIVATION_TABLE) == ACTIVATIONS == LEAN_ACTIVATIONS
    assert OUTPUT_RANGES == {n: a.target_range for n, a in ACTIVATION_TABLE.items()}
    with pytest.raises(ValueError, match="unknown activation 'relu'; allowed: linear, logistic, tanh"):
        activation("relu")


@pytest.mark.parametrize("name", ACTIVATIONS)
def test_numpy_and_torch_forms_agree(name):
    act = activation(name)
    ref = {"linear": Z, "logistic": 1.0 / (1.0 + np.exp(-Z)), "tanh": np.tanh(Z)}[name]
    out = act.numpy(Z.copy())
    np.testing.assert_allclose(out, ref, rtol=1e-14, atol=1e-16)  # Eq. 4.9: logistic = (1 + tanh(z/2)) / 2
    inplace = Z.copy()
    act.numpy_(inplace)
    np.testing.assert_array_equal(inplace, out)  # the estimator's in-place form: the same bits
    t = torch.as_tensor(Z)
    assert torch.equal(act.torch(t), act.torch_(t.clone()))  # training's in-place form: the same bits
    np.testing.assert_allclose(act.torch(t).numpy(), out, rtol=1e-15, atol=1e-16)


@pytest.mark.parametrize("name", ACTIVATIONS)
def test_derivative_from_the_output_is_autograd_of_the_forward(name):
    act = activation(name)
    z = torch.as_tensor(Z[::10], dtype=torch.float64).requires_grad_(True)
    a = act.torch(z)
    (grad,) = torch.autograd.grad(a.sum(), z)
    derivative = torch.ones_like(a) if act.derivative is None else act.derivative(a.detach())
    torch.testing.assert_close(derivative, grad, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("name", ["logistic", "tanh"])
def test_ranges_of_the_bounded_activations(name):
    act = activation(name)
    lo, hi = act.output_range
    out = act.numpy(np.array([-40.0, 0.0, 40.0]))
    assert out[0] == pytest.approx(lo, abs=1e-15) and out[2] == pytest.approx(hi, abs=1e-15)
    # the output scaling: the middle 80 % of the range (Sec. 4.3.5)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    assert act.target_range == pytest.approx((mid - 0.8 * half, mid + 0.8 * half), abs=1e-15)
    # the active input range: MATLAB's, where f' has fallen to about 7 % (tansig) of its peak
    a_lo, a_hi = act.active_input_range
    edge = act.derivative(torch.as_tensor(act.numpy(np.array([a_lo, a_hi]))))
    peak = act.derivative(torch.as_tensor(act.numpy(np.array([0.0]))))
    assert torch.allclose(edge[0], edge[1]) and 0.05 < float(edge[0] / peak[0]) < 0.1


def test_linear_is_the_identity_with_the_default_ranges():
    act = activation("linear")
    assert act.derivative is None and not act.bounded
    assert act.output_range == act.target_range == (-1.0, 1.0)
    np.testing.assert_array_equal(act.numpy(Z), Z)


@pytest.mark.parametrize("name", ["linear", "logistic", "tanh"])
def test_the_steps_the_exports_build_from_are_the_numpy_form_bit_for_bit(name):
    from ga_nas.activations import STEP_OPS, activation, apply_steps

    entry = activation(name)
    z = np.linspace(-40.0, 40.0, 4001)
    assert all(op in STEP_OPS for op, _ in entry.steps)
    assert np.array_equal(apply_steps(entry.steps, z), entry.numpy(z))
