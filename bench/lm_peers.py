"""Levenberg-Marquardt of ga-nas against its peers on the reference problem.

Reference problem: the brush tyre model (``ga_nas.tyres.BrushTyre``, Pasterkamp
Sec. 3.2, pure side slip), inputs Fy, Mz, Fz, outputs alpha and mu, 2000 training rows
(+ 500 validation rows), a 3-30-2 tanh/linear network (182 parameters), float64, min-max
scaled signals, the same initial weights (Nguyen-Widrow, seed 0) for every contender.

Contenders, in one process, each on ONE thread (torch.set_num_threads(1); OpenBLAS/MKL/OMP
thread counts set to 1 before numpy is imported):

* ga-nas ``LMTrainer`` (analytic block Gauss-Newton, Cholesky, trainlm's damping),
* torch-levenberg-marquardt 1.2.x (``LevenbergMarquardtModule``, cholesky solver, its default
  damping 1e-3 / 0.1 / 10 on the normalised J^T J / N),
* scipy ``least_squares(method="lm")`` (MINPACK lmder, QR of J every iteration) with the
  analytic Jacobian written in numpy,

plus the floor: one J^T J product of the same size, (4000 x 182)^T (4000 x 182), in torch
(gemm) and numpy (syrk), and ga-nas's epoch over each; ga-nas's epoch on each of its J^T J
kernels (``ga_nas.training.gram``: torch, syrk; best of 3, interleaved) and the one its rule
chose; the epoch and the floors again in turns (``--floor-rounds``, best of each: the ratio of
issue 22's target); and LM against Adam in time to reach a validation MSE.

Run: ``python bench/lm_peers.py [--epochs 100] [--repeats 5]``; prints a table and ends with
one JSON line of the figures. Timings are medians over repeats (per-epoch wall time); on a
shared machine they are noisy, so compare the ratios.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import importlib.util  # noqa: E402
import sys  # noqa: E402


# The peers come with the bench extra; without it, say so instead of a traceback.
def _installed(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


_MISSING = [m for m in ("scipy", "torch_levenberg_marquardt") if not _installed(m)]
if _MISSING and __name__ == "__main__":
    print(f"bench/lm_peers.py: the peers are not installed ({', '.join(_MISSING)}); "
          "install the bench extra: pip install -e '.[bench]'", file=sys.stderr)
    raise SystemExit(2)

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

from ga_nas.config.training import AdamConfig, LMConfig  # noqa: E402
from ga_nas.encoding import Architecture  # noqa: E402
from ga_nas.models import ParameterLayout  # noqa: E402
from ga_nas.training import AdamTrainer, LMTrainer, TrainingData, initial_parameters_batch  # noqa: E402
from ga_nas.tyres import BrushTyre  # noqa: E402

ARCH = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), (30,), ("tanh",), "linear")


def brush_data(n_train: int = 2000, n_val: int = 500, seed: int = 0) -> TrainingData:
    """Pure side slip of the brush tyre: alpha in [-0.15, 0.15] rad, Fz in [2, 6] kN, mu in [0.2, 1.2]."""
    tyre = BrushTyre.from_stiffness(cornering_stiffness=60_000.0, half_length=0.07, Fz_nominal=4000.0)
    rng = np.random.default_rng(seed)

    def part(n):
        alpha = rng.uniform(-0.15, 0.15, n)
        fz = rng.uniform(2000.0, 6000.0, n)
        mu = rng.uniform(0.2, 1.2, n)
        out = tyre.evaluate(alpha, fz, friction=mu)
        return np.column_stack([out["Fy"], out["Mz"], out["Fz"]]), np.column_stack([alpha, mu])

    return TrainingData.from_arrays(ARCH.inputs, ARCH.outputs, part(n_train), part(n_val))


def reference_weights() -> np.ndarray:
    """The initial weights every contender starts from: Nguyen-Widrow, seed 0, of ARCH."""
    return initial_parameters_batch(ParameterLayout.of(ARCH), "nguyen_widrow", 0, 1)[0].numpy()


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


# ------------------------------------------------------------------------------ contenders
def _train_only(data: TrainingData) -> TrainingData:
    return TrainingData(data.input_names, data.output_names, data.train, data.test, data.test)


def run_ga_nas(data, theta0, epochs, repeats):
    trainer = LMTrainer(LMConfig(epochs=epochs, min_grad=0.0, goal=0.0))
    per_epoch, result = [], None
    for _ in range(repeats):
        result = trainer.train_from(ARCH, _train_only(data), theta0)
        per_epoch.append(result.time_per_epoch_s)
    return {
        "per_epoch_s": statistics.median(per_epoch),
        "epochs": result.epochs,
        "final_mse": result.history.train_mse[-1],
        "stop_reason": result.stop_reason,
    }


def by_gram_kernel(data, theta0, epochs, rounds: int = 3) -> dict:
    """ga-nas LM's epoch on each J^T J kernel (``GA_NAS_GRAM_KERNEL``), interleaved, best of
    ``rounds``; and the kernel the machine's rule picks (what ran above)."""
    from ga_nas.machine import GRAM_KERNEL_VARIABLE, gram_kernel
    from ga_nas.training.gram import KERNELS

    chosen = gram_kernel()
    saved = os.environ.get(GRAM_KERNEL_VARIABLE)
    best = {k: float("inf") for k in KERNELS}
    try:
        for _ in range(rounds):
            for kernel in KERNELS:
                os.environ[GRAM_KERNEL_VARIABLE] = kernel
                best[kernel] = min(best[kernel], run_ga_nas(data, theta0, epochs, 1)["per_epoch_s"])
    finally:
        if saved is None:
            os.environ.pop(GRAM_KERNEL_VARIABLE, None)
        else:
            os.environ[GRAM_KERNEL_VARIABLE] = saved
    return {"chosen": chosen, "per_epoch_s": best, "fastest": min(best, key=best.get)}


def time_to_loss(data, theta0, per_epoch_s: float, targets: dict[str, float], max_epochs: int = 2000):
    """Epochs (and time, at ``per_epoch_s``) ga-nas LM needs to reach each target training MSE."""
    result = LMTrainer(LMConfig(epochs=max_epochs, min_grad=0.0)).train_from(ARCH, _train_only(data), theta0)
    out = {}
    for name, target in targets.items():
        epoch = next((i for i, v in enumerate(result.history.train_mse) if v <= target), None)
        out[name] = {"target_mse": target, "epochs": epoch, "time_s": None if epoch is None else epoch * per_epoch_s}
    return out


def _torch_model(theta0: np.ndarray) -> torch.nn.Module:
    layout = ParameterLayout.of(ARCH)
    (w1, b1), (w2, b2) = layout.split(theta0)
    model = torch.nn.Sequential(
        torch.nn.Linear(3, 30, dtype=torch.float64), torch.nn.Tanh(), torch.nn.Linear(30, 2, dtype=torch.float64)
    )
    with torch.no_grad():
        for lin, w, b in ((model[0], w1, b1), (model[2], w2, b2)):
            lin.weight.copy_(torch.tensor(np.array(w)))
            lin.bias.copy_(torch.tensor(np.array(b)))
    return model


def run_torch_lm(x, y, theta0, epochs, repeats):
    import torch_levenberg_marquardt as tlm
    from torch_levenberg_marquardt.damping import StandardDampingStrategy
    from torch_levenberg_marquardt.loss import MSELoss
    from torch_levenberg_marquardt.training import LevenbergMarquardtModule

    xt, yt = torch.as_tensor(x), torch.as_tensor(y)
    per_epoch, final = [], None
    for _ in range(repeats):
        module = LevenbergMarquardtModule(
            model=_torch_model(theta0),
            loss_fn=MSELoss(),
            damping_strategy=StandardDampingStrategy(starting_value=1e-3, dec_factor=0.1, inc_factor=10.0),
            solve_method="cholesky",
        )
        t0 = time.perf_counter()
        for _ in range(epochs):
            _, loss, stop, _ = module.training_step(xt, yt)
            if stop:
                break
        per_epoch.append((time.perf_counter() - t0) / epochs)
        with torch.no_grad():
            final = float(((module.model(xt) - yt) ** 2).mean())
    return {"per_epoch_s": statistics.median(per_epoch), "epochs": epochs, "final_mse": final,
            "version": tlm.__version__}


def _numpy_net(theta: np.ndarray, x: np.ndarray):
    layout = ParameterLayout.of(ARCH)
    (w1, b1), (w2, b2) = layout.split(theta)
    h = np.tanh(x @ w1.T + b1)
    return h, h @ w2.T + b2, w2


def run_scipy(x, y, theta0, epochs, repeats):
    from scipy.optimize import least_squares

    layout = ParameterLayout.of(ARCH)
    n, k = y.shape
    s1, s2 = layout.layers
    x_aug = np.column_stack([x, np.ones(n)])

    def residuals(theta):
        return (_numpy_net(theta, x)[1] - y).ravel()  # rows (n, k)

    def jacobian(theta):
        h, _, w2 = _numpy_net(theta, x)
        d = 1.0 - h**2  # (n, H)
        jac = np.zeros((n, k, theta.size))
        # hidden block (in+1, H): d y_k / d B1[m, i] = x~[n, m] * W2[k, i] * d[n, i]
        jac[:, :, s1.start : s1.stop] = (
            x_aug[:, None, :, None] * (w2[None, :, None, :] * d[:, None, None, :])
        ).reshape(n, k, -1)
        # output block (H+1, K): d y_k / d B2[m, k'] = h~[n, m] [k == k']
        h_aug = np.column_stack([h, np.ones(n)])
        out = np.zeros((n, k, s2.n_in + 1, k))
        for kk in range(k):
            out[:, kk, :, kk] = h_aug
        jac[:, :, s2.start : s2.stop] = out.reshape(n, k, -1)
        return jac.reshape(n * k, -1)

    jac_s = median_time(lambda: jacobian(theta0), 5)  # the analytic Jacobian alone (numpy)
    times, res = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = least_squares(residuals, theta0, jac=jacobian, method="lm", max_nfev=epochs,
                            xtol=1e-15, ftol=1e-15, gtol=1e-15)
        times.append(time.perf_counter() - t0)
    iterations = int(res.njev)
    return {"per_iteration_s": statistics.median(times) / iterations, "iterations": iterations,
            "nfev": int(res.nfev), "final_mse": float(np.mean(res.fun**2)), "status": int(res.status),
            "jacobian_s": jac_s}


def jtj_floor(repeats: int):
    j = torch.randn(4000, 182, dtype=torch.float64, generator=torch.Generator().manual_seed(0))
    jn = j.numpy()
    torch_s = median_time(lambda: j.T @ j, repeats)
    numpy_s = median_time(lambda: jn.T @ jn, repeats)  # numpy spots A.T @ A and calls syrk
    return {"torch_gemm_s": torch_s, "numpy_syrk_s": numpy_s, "floor_s": min(torch_s, numpy_s)}


def floor_interleaved(data, theta0, epochs: int, rounds: int) -> dict:
    """ga-nas's epoch and the two J^T J floors measured in turns (``rounds`` times), the best of
    each: the ratio of issue 22's target (an epoch at most 1.1x the faster floor), not skewed by a
    change of the machine's load between two separate measurements."""
    ours, gemm, syrk = [], [], []
    for _ in range(rounds):
        ours.append(run_ga_nas(data, theta0, epochs, 1)["per_epoch_s"])
        floor = jtj_floor(20)
        gemm.append(floor["torch_gemm_s"])
        syrk.append(floor["numpy_syrk_s"])
    faster = min(min(gemm), min(syrk))
    return {"rounds": rounds, "ours_s": min(ours), "torch_gemm_s": min(gemm), "numpy_syrk_s": min(syrk),
            "ours_over_faster_floor": min(ours) / faster, "ours": ours, "gemm": gemm, "syrk": syrk}


def lm_vs_adam(data, seed: int = 0):
    """Time for LM and Adam (same initial weights) to reach a validation MSE both reach.

    Time to an epoch = epoch index x the run's mean time per epoch."""
    lm = LMTrainer(LMConfig(epochs=300, max_fail=20)).train(ARCH, data, seed=seed)
    adam = AdamTrainer(AdamConfig(epochs=3000, learning_rate=0.01, patience=200)).train(ARCH, data, seed=seed)
    target = 1.25 * max(min(lm.history.val_mse), min(adam.history.val_mse))

    def time_to(result):
        epoch = next(i for i, v in enumerate(result.history.val_mse) if v <= target)
        return epoch, epoch * result.time_per_epoch_s

    (lm_epoch, lm_s), (adam_epoch, adam_s) = time_to(lm), time_to(adam)
    return {
        "target_val_mse": target,
        "lm": {"epochs": lm_epoch, "time_s": lm_s, "best_val_mse": min(lm.history.val_mse)},
        "adam": {"epochs": adam_epoch, "time_s": adam_s, "best_val_mse": min(adam.history.val_mse)},
        "adam_over_lm": adam_s / lm_s if lm_s > 0 else float("inf"),
    }


def _epoch_only(epochs: int, repeats: int) -> None:
    """Child mode of :func:`pin_cost`: ga-nas LM's time per epoch in this process, as JSON."""
    from ga_nas.machine import kernel_record

    torch.set_num_threads(1)
    data = brush_data()
    theta0 = reference_weights()
    ours = run_ga_nas(data, theta0, epochs, repeats)
    print(json.dumps({"per_epoch_s": ours["per_epoch_s"], "final_mse": ours["final_mse"], "kernels": kernel_record()}))


def pin_cost(epochs: int, repeats: int, rounds: int) -> dict:
    """ga-nas LM's time per epoch with the kernel pins (ga_nas/machine.py) and without, each in
    a fresh process (MKL reads its setting when a process starts), interleaved over ``rounds``."""
    import subprocess

    from ga_nas.machine import PINS, SET_BY_GA_NAS

    bare = {k: v for k, v in os.environ.items() if k not in (*PINS, SET_BY_GA_NAS)}
    bare["GA_NAS_REEXEC"] = "1"  # (a marker only: this script does not start itself again)
    pinned = {**bare, **{k: os.environ.get(k, v) for k, v in PINS.items()}}
    times: dict[str, list[float]] = {"pinned": [], "unpinned": []}
    kernels = {}
    for _ in range(rounds):
        for name, env in (("pinned", pinned), ("unpinned", bare)):
            out = subprocess.run([sys.executable, __file__, "--epoch-only", "--epochs", str(epochs),
                                  "--repeats", str(repeats)], env=env, capture_output=True, text=True, check=True)
            doc = json.loads(out.stdout.strip().splitlines()[-1])
            times[name].append(doc["per_epoch_s"])
            kernels[name] = doc["kernels"]
    pinned_s, unpinned_s = min(times["pinned"]), min(times["unpinned"])
    return {"pinned_s": pinned_s, "unpinned_s": unpinned_s, "pinned_over_unpinned": pinned_s / unpinned_s,
            "rounds": rounds, "times": times, "kernels": kernels}


def profile_epoch(epochs: int) -> None:
    """Where ga-nas's LM epoch goes: cProfile over ``epochs`` epochs (after one warm-up run), the
    steps' internal time as shares of the whole."""
    import cProfile
    import pstats

    torch.set_num_threads(1)
    data = brush_data()
    theta0 = reference_weights()
    run_ga_nas(data, theta0, epochs, 1)
    profiler = cProfile.Profile()
    profiler.enable()
    run_ga_nas(data, theta0, epochs, 1)
    profiler.disable()
    stats = pstats.Stats(profiler).stats  # (file, line, name) -> (calls, primitive, internal, cumulative, callers)
    total = sum(v[2] for v in stats.values())
    # built-in functions are named like "<built-in method torch.bmm>" or "<method 'tanh_' of ...>"
    steps = {"syrk (gram.add_gram_)": "add_gram_", "tanh": "'tanh_'", "cholesky": "linalg_cholesky_ex",
             "cholesky_solve": "torch.cholesky_solve", "bmm": "torch.bmm", "mul": "torch.mul>"}
    shares = {step: sum(v[2] for k, v in stats.items() if k[2] == name or (k[0] == "~" and name in k[2])) / total
              for step, name in steps.items()}
    shares["the rest (Python, small tensor operations)"] = 1.0 - sum(shares.values())
    print(f"ga-nas LM, {epochs} epochs profiled, {total / epochs * 1e3:.3f} ms per epoch under cProfile")
    for step, share in shares.items():
        print(f"  {step:<45}{share:7.1%}")
    print(json.dumps({"profile": shares, "per_epoch_s_profiled": total / epochs, "epochs": epochs}))


def stage_times(epochs: int, runs: int = 6) -> None:
    """Where ga-nas's LM epoch goes without cProfile's overhead: the steps of the epoch timed by
    wrapping them (best of ``runs`` runs of ``epochs`` epochs, per epoch), then the kernels whose
    bits are fixed, each timed alone on the epoch's shapes (best of 5 x 300 calls), against the
    floor measured in the same process."""
    import collections

    from ga_nas.training import gram, kernels, lm, restarts

    torch.set_num_threads(1)
    spent: dict[str, float] = collections.defaultdict(float)
    calls: dict[str, int] = collections.defaultdict(int)

    def wrap(owner, name, label):
        inner = getattr(owner, name)

        def timed(*a, **k):
            t0 = time.perf_counter()
            try:
                return inner(*a, **k)
            finally:
                spent[label] += time.perf_counter() - t0
                calls[label] += 1
        setattr(owner, name, timed)
        return inner

    saved_labels = [("the system and the checks (LMBatch.checks)", lm._LMBatch, "checks"),
                    ("  of which the syrk", gram, "add_gram_"),
                    ("the damped steps (LMBatch.epoch)", lm._LMBatch, "epoch"),
                    ("  of which the trial forward passes", kernels.BatchedMLP, "sse"),
                    ("the bookkeeping (RestartBook.record)", restarts.RestartBook, "record")]
    saved = [(owner, name, wrap(owner, name, label)) for label, owner, name in saved_labels]
    data = brush_data()
    theta0 = reference_weights()
    best = None
    try:
        for _ in range(runs):
            spent.clear()
            calls.clear()
            t0 = time.perf_counter()
            result = run_ga_nas(data, theta0, epochs, 1)
            total = time.perf_counter() - t0
            if best is None or total < best[0]:
                best = (total, dict(spent), result["epochs"], dict(calls))
    finally:
        for owner, name, inner in saved:
            setattr(owner, name, inner)
    total, steps, n, counted = best
    # every forward pass but the first (the initial weights' SSE) is a trial step (no validation
    # split here: run_ga_nas trains on the training rows only)
    trials = (counted.get("  of which the trial forward passes", 1) - 1) / n

    def alone(fn, repeats: int = 300) -> float:
        fn()
        out = float("inf")
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(repeats):
                fn()
            out = min(out, (time.perf_counter() - t0) / repeats)
        return out

    # the reference problem's shapes: rows, inputs + 1, hidden nodes, outputs, parameters
    layout = ParameterLayout.of(ARCH)
    rows, n_in, hidden, k, p = data.train.n, len(ARCH.inputs) + 1, ARCH.hidden[0], len(ARCH.outputs), layout.n_params
    width = (hidden + 1) + n_in * hidden + k  # [a~_o | Z | e]
    f64 = torch.float64
    gen = torch.Generator().manual_seed(0)
    x = torch.rand(1, rows, n_in, dtype=f64, generator=gen)
    w1 = torch.rand(1, n_in, hidden, dtype=f64, generator=gen)
    h = torch.bmm(x, w1)
    a = torch.rand(1, rows, hidden + 1, dtype=f64, generator=gen)
    w2 = torch.rand(1, hidden + 1, k, dtype=f64, generator=gen)
    m = torch.rand(1, p, p, dtype=f64, generator=gen)
    m = m @ m.transpose(1, 2) + p * torch.eye(p, dtype=f64)
    factor, _ = torch.linalg.cholesky_ex(m)
    rhs = torch.rand(1, p, 1, dtype=f64, generator=gen)
    aze = np.random.default_rng(0).random((rows, width))
    out = np.empty((width, width))
    kernel = {f"syrk of [a~_o | Z | e] ({rows} x {width})": alone(lambda: np.matmul(aze.T, aze, out=out), 100),
              f"tanh of {rows} x {hidden} (with its copy)": alone(lambda: h.clone().tanh_()),
              f"first layer's product ({rows}x{n_in} @ {n_in}x{hidden})": alone(lambda: torch.bmm(x, w1)),
              f"output layer's product ({rows}x{hidden + 1} @ {hidden + 1}x{k})": alone(lambda: torch.bmm(a, w2)),
              f"Cholesky of {p} x {p}": alone(lambda: torch.linalg.cholesky_ex(m)),
              "its solve": alone(lambda: torch.cholesky_solve(rhs, factor))}
    syrk, *per_trial = kernel.values()  # one syrk an epoch; the rest once per trial step
    fixed = syrk + trials * sum(per_trial)
    floor = jtj_floor(20)["floor_s"]
    ms = 1e3
    print(f"ga-nas LM, best of {runs} runs of {n} epochs: {total / n * ms:.3f} ms per epoch, "
          f"{trials:.2f} trial steps per epoch")
    for label in [s[0] for s in saved_labels]:
        print(f"  {label:<48}{steps.get(label, 0.0) / n * ms:8.3f} ms")
    print("the kernels whose bits are fixed, each alone (best of 5 x 300 calls):")
    for label, t in kernel.items():
        print(f"  {label:<48}{t * ms:8.3f} ms")
    print(f"one epoch's fixed kernels (the syrk, {trials:.2f} trial steps): {fixed * ms:.3f} ms; "
          f"the faster floor {floor * ms:.3f} ms: {fixed / floor:.2f}x; the epoch {total / n / floor:.2f}x")
    print(json.dumps({"stages": {"per_epoch_s": total / n, "epochs": n, "trial_steps_per_epoch": trials,
                                 "steps_s": {k.strip(): v / n for k, v in steps.items()},
                                 "kernels_s": kernel, "fixed_kernels_s": fixed, "floor_s": floor}}))


def _ratio(a: float, b: float | None) -> float | None:
    return None if not b else a / b


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--epochs", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--peer-repeats", type=int, default=3)
    parser.add_argument("--pin-rounds", type=int, default=5, help="rounds of the pinned/unpinned comparison (0: skip)")
    parser.add_argument("--floor-rounds", type=int, default=5,
                        help="rounds of ga-nas's epoch and the floors measured in turns (0: skip)")
    parser.add_argument("--stages", action="store_true",
                        help="only time ga-nas's epoch by step and its fixed kernels alone (no cProfile), and exit")
    parser.add_argument("--turns-only", action="store_true",
                        help="only ga-nas's epoch and the two floors in turns (--floor-rounds rounds of --epochs "
                             "epochs), as one JSON line, and exit: to compare two checkouts run in alternation")
    parser.add_argument("--epoch-only", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--profile", action="store_true",
                        help="only profile ga-nas's epochs (cProfile): the share of each step, and exit")
    args = parser.parse_args()
    if args.epoch_only:
        _epoch_only(args.epochs, args.repeats)
        return
    if args.profile:
        profile_epoch(args.epochs)
        return
    if args.stages:
        stage_times(args.epochs)
        return
    if args.turns_only:
        torch.set_num_threads(1)
        theta0 = reference_weights()
        turns = floor_interleaved(brush_data(), theta0, args.epochs, max(1, args.floor_rounds))
        import ga_nas  # the package measured (PYTHONPATH picks a checkout other than the installed one)

        print(json.dumps({"ga_nas": os.path.dirname(os.path.abspath(ga_nas.__file__)), **turns}))
        return
    torch.set_num_threads(1)

    data = brush_data()
    layout = ParameterLayout.of(ARCH)
    theta0 = reference_weights()
    problem = LMTrainer().prepare(ARCH, data)  # the scaled signals every contender trains on
    x = problem.train.x.numpy().copy()
    y = problem.train.y.numpy().copy()

    ours = run_ga_nas(data, theta0, args.epochs, args.repeats)
    peer = run_torch_lm(x, y, theta0, args.epochs, args.peer_repeats)
    minpack = run_scipy(x, y, theta0, args.epochs, args.peer_repeats)
    floor = jtj_floor(max(20, args.repeats))
    kernels = by_gram_kernel(data, theta0, args.epochs)
    turns = floor_interleaved(data, theta0, args.epochs, args.floor_rounds) if args.floor_rounds else None
    same_loss = time_to_loss(data, theta0, ours["per_epoch_s"],
                             {"torch_lm": peer["final_mse"], "scipy_lm": minpack["final_mse"]})
    race = lm_vs_adam(data)
    pins = pin_cost(args.epochs, args.repeats, args.pin_rounds) if args.pin_rounds else None
    peer_total = peer["per_epoch_s"] * peer["epochs"]
    minpack_total = minpack["per_iteration_s"] * minpack["iterations"]

    figures = {
        "problem": {"rows": problem.train.n, "network": ARCH.describe(), "n_params": layout.n_params,
                    "dtype": "float64", "torch_threads": torch.get_num_threads()},
        "ga_nas_lm": ours,
        "torch_lm": peer,
        "scipy_lm": minpack,
        "jtj_floor": floor,
        "gram_kernel": kernels,
        "floor_interleaved": turns,
        "ratios": {
            "torch_lm_per_epoch_over_ours": peer["per_epoch_s"] / ours["per_epoch_s"],
            "scipy_per_iteration_over_ours": minpack["per_iteration_s"] / ours["per_epoch_s"],
            "ours_over_floor": ours["per_epoch_s"] / floor["floor_s"],
            "ours_over_torch_gemm": ours["per_epoch_s"] / floor["torch_gemm_s"],
            "ours_over_numpy_syrk": ours["per_epoch_s"] / floor["numpy_syrk_s"],
            "torch_lm_time_over_ours_at_its_final_loss": _ratio(peer_total, same_loss["torch_lm"]["time_s"]),
            "scipy_time_over_ours_at_its_final_loss": _ratio(minpack_total, same_loss["scipy_lm"]["time_s"]),
        },
        "same_loss": same_loss,
        "lm_vs_adam": race,
        "kernel_pins": pins,
    }

    ms = 1e3
    print(f"reference problem: brush tyre, {problem.train.n} training rows, {ARCH.describe()}, "
          f"{layout.n_params} parameters, float64, 1 torch thread (BLAS threads 1)")
    print(f"{'contender':<34}{'ms/epoch':>10}{'epochs':>8}{'final train MSE':>18}")
    print(f"{'ga-nas LM':<34}{ours['per_epoch_s'] * ms:>10.3f}{ours['epochs']:>8}{ours['final_mse']:>18.4e}")
    print(f"{'torch-levenberg-marquardt ' + peer['version']:<34}{peer['per_epoch_s'] * ms:>10.3f}"
          f"{peer['epochs']:>8}{peer['final_mse']:>18.4e}")
    print(f"{'scipy least_squares(lm) per iter':<34}{minpack['per_iteration_s'] * ms:>10.3f}"
          f"{minpack['iterations']:>8}{minpack['final_mse']:>18.4e}   (nfev {minpack['nfev']}; "
          f"of which the numpy Jacobian {minpack['jacobian_s'] * ms:.1f} ms)")
    print(f"J^T J floor (4000x182)^T(4000x182): torch gemm {floor['torch_gemm_s'] * ms:.3f} ms, "
          f"numpy syrk {floor['numpy_syrk_s'] * ms:.3f} ms")
    r = figures["ratios"]
    print(f"ratios: torch-LM / ours {r['torch_lm_per_epoch_over_ours']:.1f}x per epoch, "
          f"scipy / ours {r['scipy_per_iteration_over_ours']:.1f}x per iteration, "
          f"ours / floor {r['ours_over_floor']:.2f}x (torch gemm {r['ours_over_torch_gemm']:.2f}x, "
          f"numpy syrk {r['ours_over_numpy_syrk']:.2f}x)")
    if turns is not None:
        print(f"in turns, best of {turns['rounds']}: ga-nas LM {turns['ours_s'] * ms:.3f} ms/epoch, floors torch gemm "
              f"{turns['torch_gemm_s'] * ms:.3f} ms, numpy syrk {turns['numpy_syrk_s'] * ms:.3f} ms: ours / faster floor "
              f"{turns['ours_over_faster_floor']:.2f}x (target of issue 22: at most 1.1)")
    print(f"J^T J kernel that ran: {kernels['chosen']} (ga_nas.machine.gram_kernel); best of 3 per epoch: "
          + ", ".join(f"{k} {v * ms:.3f} ms" for k, v in kernels["per_epoch_s"].items())
          + f"; fastest {kernels['fastest']}")
    for name, total in (("torch-LM", peer_total), ("scipy", minpack_total)):
        key = "torch_lm" if name == "torch-LM" else "scipy_lm"
        hit = same_loss[key]
        reached = "not reached" if hit["epochs"] is None else f"{hit['epochs']} epochs, {hit['time_s']:.3f} s"
        print(f"to {name}'s final MSE {hit['target_mse']:.4e}: {name} {total:.3f} s, ga-nas LM {reached}")
    print(f"LM vs Adam to val MSE {race['target_val_mse']:.3e}: LM {race['lm']['time_s']:.3f} s "
          f"({race['lm']['epochs']} epochs), Adam {race['adam']['time_s']:.3f} s ({race['adam']['epochs']} epochs), "
          f"Adam/LM {race['adam_over_lm']:.1f}x")
    if pins is not None:
        print(f"kernel pins (ga_nas/machine.py): {pins['pinned_s'] * ms:.3f} ms/epoch pinned, {pins['unpinned_s'] * ms:.3f} "
              f"unpinned (best of {pins['rounds']} fresh processes each, interleaved): pinned/unpinned "
              f"{pins['pinned_over_unpinned']:.3f}; MKL branch {pins['kernels']['pinned'].get('mkl_cnr_branch')} against "
              f"{pins['kernels']['unpinned'].get('mkl_cnr_branch')}")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
