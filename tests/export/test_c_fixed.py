"""Fixed point and the generated code's hygiene: the tanh table within its stated bound, the
network within its stated bound at the corners of the saturation range (no sum wraps), inputs
beyond it saturate, and no dynamic memory in any precision."""

from __future__ import annotations

import itertools
import re
import shutil
import subprocess

import numpy as np
import pytest
from c_helpers import model_folder, random_network, tyre_signals

from ga_nas.estimator import FilterSettings
from ga_nas.export.c import describe_estimator, generate, load_model
from ga_nas.export.c.compile import CFLAGS, compile_c
from ga_nas.export.c.fixed import FORMATS, tanh_error_bound
from ga_nas.export.c.precision import PRECISIONS

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler (cc)")


@pytest.fixture(scope="module")
def signals():
    return tyre_signals(n_series=2, n=300, seed=7)


def _generated(tmp_path, signals, precision, *, hidden=(6,), acts=("tanh",), out="linear", scale=1.0, seed=0):
    net = random_network(signals, ("Fy", "Mz", "Fz"), ("alpha", "mu_u"), hidden, acts, out, seed=seed, scale=scale)
    loaded = load_model(model_folder(tmp_path / f"model-{precision}-{seed}", net))
    plan = describe_estimator(loaded.estimator, FilterSettings())
    return generate(plan, PRECISIONS[precision], "est", version="test"), loaded.estimator, plan


TANH_DRIVER = """#include <stdio.h>
#include "est.c"
int main(void)
{
    double worst = 0.0;
    long long x;
    for (x = -%(reach)dLL; x <= %(reach)dLL; x += %(step)dLL) {
        double got = (double)est_tanh_q((%(acc)s)x) / %(one)s;
        double err = fabs(got - tanh((double)x / %(arg)s));
        if (err > worst) { worst = err; }
    }
    printf("%%.17g\\n", worst);
    return 0;
}
"""


@pytest.mark.parametrize("precision", ["q15", "q31"])
def test_the_tanh_table_is_within_its_stated_bound(tmp_path, signals, precision):
    fmt = FORMATS[precision]
    generated, _, _ = _generated(tmp_path, signals, precision)
    for name, data in generated.files.items():
        (tmp_path / name).write_bytes(data)
    arg = 2**fmt.tanh_arg_frac
    reach = 9 * arg  # beyond the table's 8 too
    step = (reach // 3_000_000) | 1  # about six million arguments, odd so that they hit every phase
    (tmp_path / "tanh.c").write_text(TANH_DRIVER % {"reach": reach, "step": step, "acc": fmt.acc_type,
                                                    "one": f"{2.0 ** fmt.frac!r}", "arg": f"{float(arg)!r}"})
    compile_c([tmp_path / "tanh.c"], tmp_path / "tanh", flags=[f for f in CFLAGS if f != "-pedantic"])
    worst = float(subprocess.run([str(tmp_path / "tanh")], capture_output=True, text=True, check=True).stdout)
    bound = tanh_error_bound(fmt)
    assert worst <= bound, (worst, bound)
    assert worst > bound / 10  # the bound is not idle
    assert f"|tanh_q(x) - tanh(x)| <= {bound:.3g}" in generated.header


TANH_REAL_DRIVER = """#include <stdio.h>
#include "est.c"
int main(void)
{
    double worst = 0.0;
    long i;
    for (i = -4000000L; i <= 4000000L; i++) {
        est_real x = (est_real)((double)i * 5.0e-6 * 1.0000001);
        double err = fabs((double)est_tanh(x) - tanh((double)x));
        if (err > worst) { worst = err; }
    }
    printf("%.17g\\n", worst);
    return 0;
}
"""


@pytest.mark.parametrize("precision", ["double", "float"])
def test_the_floating_point_tanh_is_within_its_stated_bound_and_libm_tanh_is_not_called(tmp_path, signals,
                                                                                         precision):
    from ga_nas.export.c.emit_network import DOUBLE_TANH_BOUND, FLOAT_TANH_BOUND

    bound = FLOAT_TANH_BOUND if precision == "float" else DOUBLE_TANH_BOUND
    generated, _, _ = _generated(tmp_path, signals, precision, acts=("logistic",), out="tanh")
    assert not re.search(r"= tanhf?\(", generated.source) and f"|error| <= {bound:g}" in generated.header
    for name, data in generated.files.items():
        (tmp_path / name).write_bytes(data)
    (tmp_path / "tanh.c").write_text(TANH_REAL_DRIVER)
    compile_c([tmp_path / "tanh.c"], tmp_path / "tanh")
    worst = float(subprocess.run([str(tmp_path / "tanh")], capture_output=True, text=True, check=True).stdout)
    assert bound / 10 < worst <= bound


NET_DRIVER = """#include <stdio.h>
#include "est.c"
int main(int argc, char **argv)
{
    FILE *fin = fopen(argv[1], "rb");
    FILE *fout = fopen(argv[2], "wb");
    double row[3];
    double res[2];
    est_real x[3];
    est_real y[2];
    unsigned i;
    (void)argc;
    while (fread(row, sizeof(double), 3U, fin) == 3U) {
        for (i = 0U; i < 3U; i++) { x[i] = (est_real)row[i]; }
        est_net0(x, y);
        for (i = 0U; i < 2U; i++) { res[i] = (double)y[i]; }
        fwrite(res, sizeof(double), 2U, fout);
    }
    fclose(fin);
    return fclose(fout);
}
"""


def _run_net(tmp_path, generated, x: np.ndarray) -> np.ndarray:
    for name, data in generated.files.items():
        (tmp_path / name).write_bytes(data)
    (tmp_path / "net.c").write_text(NET_DRIVER)
    compile_c([tmp_path / "net.c"], tmp_path / "net")
    np.ascontiguousarray(x, dtype="<f8").tofile(tmp_path / "x.bin")
    subprocess.run([str(tmp_path / "net"), str(tmp_path / "x.bin"), str(tmp_path / "y.bin")], check=True)
    return np.fromfile(tmp_path / "y.bin", dtype="<f8").reshape(-1, 2)


@pytest.mark.parametrize("precision", ["q15", "q31"])
def test_no_sum_wraps_at_the_corners_of_the_saturation_range_and_beyond_it_inputs_saturate(tmp_path, signals,
                                                                                           precision):
    # large weights, two layers: the accumulators are pushed to their proved limits
    generated, estimator, _ = _generated(tmp_path, signals, precision, hidden=(8, 5), acts=("linear", "logistic"),
                                         out="tanh", scale=4.0, seed=3)
    fixed = generated.fixed[0]
    limits = np.array(fixed.input_limits)
    corners = np.array(list(itertools.product(*limits)))
    outward = np.array(list(itertools.product(*[(-1.0, 1.0)] * 3))) * (limits[:, 1] - limits[:, 0])
    inside = np.random.default_rng(0).uniform(limits[:, 0], limits[:, 1], size=(500, 3))
    far = np.vstack([corners + 0.5 * outward, corners + 1e6 * outward])
    got = _run_net(tmp_path, generated, np.vstack([corners, inside, far]))
    exact = estimator.forward_pass.forward(np.vstack([corners, inside]))
    error = np.abs(got[: len(exact)] - exact).max(axis=0)
    assert np.all(error <= np.array(fixed.output_bounds)), (error, fixed.output_bounds)
    # beyond the range the scaled inputs saturate: the outputs of the corners, not a wrapped value
    np.testing.assert_array_equal(got[len(exact):len(exact) + len(corners)], got[: len(corners)])
    np.testing.assert_array_equal(got[len(exact) + len(corners):], got[: len(corners)])


FORBIDDEN = ("malloc", "calloc", "realloc", "free")
MATH = {"exp", "sqrt", "sqrtf", "fabs", "fabsf"}


@pytest.mark.parametrize("precision", list(PRECISIONS))
def test_no_dynamic_memory_and_nothing_beyond_math_h(tmp_path, signals, precision):
    generated, _, _ = _generated(tmp_path, signals, precision)
    for name, data in generated.files.items():
        (tmp_path / name).write_bytes(data)
    text = generated.source + generated.header
    assert not [w for w in FORBIDDEN if re.search(rf"\b{w}\b", text)]
    includes = set(re.findall(r"#include\s+(\S+)", text))
    assert includes <= {'"est.h"', "<math.h>", "<stdint.h>"}
    assert ("<stdint.h>" in includes) == (precision in ("q15", "q31"))
    assert not re.search(r"^(?!static const)[a-z].*=", "\n".join(
        line for line in generated.source.splitlines() if not line.startswith((" ", "}", "/*", "#", "{"))), re.M)
    obj = tmp_path / "est.o"
    compile_c([tmp_path / "est.c"], obj, link=False)
    nm = subprocess.run(["nm", "-u", str(obj)], capture_output=True, text=True, check=True).stdout.split()
    undefined = {s for s in nm if s != "U"}
    assert undefined <= MATH, undefined
    defined = subprocess.run(["nm", str(obj)], capture_output=True, text=True, check=True).stdout
    assert not re.search(r" [BbDd] ", defined)  # no writable object: no global mutable state
    # linked with the allocator's symbols made absent: a reference to one could not resolve
    (tmp_path / "main.c").write_text('#include "est.h"\nint main(void)\n{\n    est_state s;\n    est_init(&s);\n'
                                     "    return (s.last_mu > 0) ? 0 : 1;\n}\n")
    wrap = "-Wl," + ",".join(f"--wrap={w}" for w in FORBIDDEN)
    compile_c([tmp_path / "main.c", obj], tmp_path / "main", extra=[wrap])
    assert subprocess.run([str(tmp_path / "main")], check=False).returncode == 0
