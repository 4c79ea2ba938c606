"""``ga-nas export --format c``: from a model folder and from a run, the check on a data file,
identical bytes for identical requests, and bad requests refused with one line, nothing written."""

from __future__ import annotations

import hashlib
import json
import re
import shutil

import pytest
from c_helpers import model_folder, random_network, tyre_signals

from ga_nas.models import MODEL_JSON, MODEL_WEIGHTS

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler (cc)")


@pytest.fixture(scope="module")
def signals():
    return tyre_signals(n_series=3, n=200, seed=5)


@pytest.fixture
def model(tmp_path, signals):
    net = random_network(signals, ("Fy_Fz", "Mz_Fz", "Fz"), ("alpha", "mu_u"), (4,), ("tanh",), seed=2)
    return model_folder(tmp_path / "model", net)


@pytest.fixture
def data_csv(tmp_path, signals):
    path = tmp_path / "signals.csv"
    signals.to_csv(path, index=False)
    return path


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ga-nas: error: "), err
    return lines[0]


def test_a_model_folder_exports_to_c_and_the_check_prints_the_largest_differences(cli, tmp_path, model, data_csv):
    code, out, err = cli("export", model, "--out", tmp_path / "c", "--format", "c", "--check", data_csv,
                         "--filter", "10,0.25")
    assert code == 0, err
    assert sorted(p.name for p in (tmp_path / "c").iterdir()) == ["friction_estimator.c", "friction_estimator.h"]
    assert "600 samples in 3 series" in out and "largest |C - Python|" in out
    assert "met      estimates within 1e-12" in out and "NOT MET" not in out
    header = (tmp_path / "c" / "friction_estimator.h").read_text()
    for name in (MODEL_JSON, MODEL_WEIGHTS):
        assert hashlib.sha256((model / name).read_bytes()).hexdigest() in header
    assert "filter.length = 10" in header and "in[0]  Fy" in header and "Fy_Fz = Fy / Fz" in header
    code, out, err = cli("export", model, "--out", tmp_path / "q", "--format", "c", "--precision", "q15",
                         "--c-name", "fe", "--no-filter", "--check", data_csv, "--json")
    assert code == 0, err
    doc = json.loads(out)["c"]
    assert doc["precision"] == "q15" and doc["check"]["verdicts"][0]["met"]
    assert sorted(p.name for p in (tmp_path / "q").iterdir()) == ["fe.c", "fe.h"]


def test_the_same_model_and_options_give_the_same_bytes_without_dates_or_paths(cli, tmp_path, model):
    texts = []
    for target in ("one", "two"):
        code, _, err = cli("export", model, "--out", tmp_path / target, "--format", "c", "--precision", "q31")
        assert code == 0, err
        texts.append({p.name: p.read_bytes() for p in (tmp_path / target).iterdir()})
    assert texts[0] == texts[1]
    for data in texts[0].values():
        text = data.decode("ascii")
        assert str(tmp_path) not in text and "/tmp" not in text
        assert not re.search(r"\b20\d\d-\d\d-\d\d\b", text)  # no date
    code, _, err = cli("export", model, "--out", tmp_path / "three", "--format", "c", "--precision", "float")
    assert code == 0, err
    assert (tmp_path / "three" / "friction_estimator.c").read_bytes() != texts[0]["friction_estimator.c"]


def test_a_run_exports_its_member_and_the_c_together(cli, tmp_path, finished_run):
    out_dir = tmp_path / "export"
    code, out, err = cli("export", finished_run, "--out", out_dir, "--format", "c", "--member", "2")
    assert code == 0, err
    assert "exported rank 2" in out and "friction_estimator.h + friction_estimator.c: precision double" in out
    names = {p.name for p in out_dir.iterdir()}
    assert {MODEL_JSON, MODEL_WEIGHTS, "friction_estimator.h", "friction_estimator.c"} <= names
    header = (out_dir / "friction_estimator.h").read_text()
    assert hashlib.sha256((out_dir / MODEL_JSON).read_bytes()).hexdigest() in header  # the model written beside it
    assert "model.pt" not in names and "model.onnx" not in names
    code, _, err = cli("export", finished_run, "--out", out_dir, "--format", "c")
    assert code == 2 and "already holds" in _one_error_line(err)


def test_fixed_point_for_inputs_without_a_finite_range_is_refused(cli, tmp_path, signals):
    net = random_network(signals, ("Fy", "Mz", "Fz"), ("alpha", "mu"), (3,), ("tanh",), scaling="standard")
    folder = model_folder(tmp_path / "standard", net)
    code, _, err = cli("export", folder, "--out", tmp_path / "c", "--format", "c", "--precision", "q15")
    line = _one_error_line(err)
    assert code == 2 and "--precision q15" in line and "no finite range" in line and "standard scaling" in line
    assert not (tmp_path / "c").exists()
    code, _, err = cli("export", folder, "--out", tmp_path / "c", "--format", "c", "--precision", "double")
    assert code == 0, err  # floating point is fine


def test_an_existing_output_is_replaced_only_with_force(cli, tmp_path, model):
    target = tmp_path / "c"
    assert cli("export", model, "--out", target, "--format", "c")[0] == 0
    (target / "friction_estimator.c").write_text("mine")
    code, _, err = cli("export", model, "--out", target, "--format", "c")
    line = _one_error_line(err)
    assert code == 2 and "already holds friction_estimator.h, friction_estimator.c" in line and "--force" in line
    assert (target / "friction_estimator.c").read_text() == "mine"
    code, _, err = cli("export", model, "--out", target, "--format", "c", "--force")
    assert code == 0, err
    assert (target / "friction_estimator.c").read_text() != "mine"


def test_a_model_folder_whose_sha256s_do_not_match_is_refused(cli, tmp_path, model):
    doc = json.loads((model / MODEL_JSON).read_text())
    doc["files"] = {MODEL_WEIGHTS: hashlib.sha256((model / MODEL_WEIGHTS).read_bytes()).hexdigest()}
    (model / MODEL_JSON).write_text(json.dumps(doc))
    assert cli("export", model, "--out", tmp_path / "ok", "--format", "c")[0] == 0  # recorded and matching
    weights = bytearray((model / MODEL_WEIGHTS).read_bytes())
    weights[-1] ^= 0x01  # one bit of the last weight
    (model / MODEL_WEIGHTS).write_bytes(bytes(weights))
    code, _, err = cli("export", model, "--out", tmp_path / "c", "--format", "c")
    line = _one_error_line(err)
    assert code == 2 and "SHA-256" in line and MODEL_WEIGHTS in line
    assert not (tmp_path / "c").exists()


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (("--precision", "q15"), "--precision: for the C export only; add c to --format"),
        (("--format", "c", "--precision", "q7"), "--precision 'q7': allowed are double, float, q15, q31"),
        (("--format", "c", "--c-name", "Bad-Name"), "--c-name 'Bad-Name': must be a C identifier"),
        (("--format", "c", "--c-name", "int"), "--c-name 'int'"),
        (("--format", "c,onnx"), "exports to --format c only, not onnx"),
        (("--format", "c", "--filter", "0,0.3"), "--filter"),
        (("--format", "java"), "unknown format(s) java; allowed: safetensors, torchscript, onnx, c"),
    ],
)
def test_bad_requests_get_one_line_and_write_nothing(cli, tmp_path, model, args, expected):
    code, out, err = cli("export", model, "--out", tmp_path / "c", *args)
    assert code == 2 and expected in _one_error_line(err), err
    assert not (tmp_path / "c").exists() and out == ""


def test_a_look_up_table_file_is_refused(cli, tmp_path):
    table = tmp_path / "table.npz"
    table.write_bytes(b"PK")
    code, _, err = cli("export", table, "--out", tmp_path / "c", "--format", "c")
    assert code == 2 and "table.npz: a file, not a run directory or a model folder" in _one_error_line(err)
    assert not (tmp_path / "c").exists()


def test_check_data_without_a_signal_is_refused_and_nothing_written(cli, tmp_path, model, signals):
    path = tmp_path / "no_mz.csv"
    signals.drop(columns=["Mz"]).to_csv(path, index=False)
    code, _, err = cli("export", model, "--out", tmp_path / "c", "--format", "c", "--check", path)
    line = _one_error_line(err)
    assert code == 2 and "'Mz'" in line and "no_mz.csv" in line
    assert not (tmp_path / "c").exists()
