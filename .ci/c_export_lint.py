#!/usr/bin/env python3
"""Static analysis of the generated C as an ECU team runs it: cppcheck with its MISRA C 2012
add-on over ``<name>.c`` + ``<name>.h`` of every precision (double, float, q15, q31) for small
networks of several shapes (derived inputs, one and two hidden layers, with and without the
filter), each with a caller (``app.c``) that uses the API as an application would.

Every finding in the generated files must be a rule listed in ``DEVIATIONS`` (the same list,
with the reasons, is in docs/c_export.md); anything else fails (exit 1). Without cppcheck the
script says so and exits 2.

    apt-get install cppcheck          # Debian's package; the MISRA add-on comes with it
    python .ci/c_export_lint.py       # or: python .ci/c_export_lint.py path/to/name.c ...
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

#: rule -> why the generated code keeps it (docs/c_export.md, "Static analysis")
DEVIATIONS: dict[str, str] = {}

APP = """#include "{name}.h"

int main(void)
{{
    {name}_state s;
    {name}_out out;
    {name}_real in[{up}_N_IN] = {{ 0 }};
    {name}_count done;
    int status;

    {name}_init(&s);
    status = {name}_step(&s, in, &out);
    done = {name}_batch(&s, 1U, in, &out);
    return ((status == {up}_OK) && (done == 1U)) ? 0 : 1;
}}
"""
FINDING = re.compile(r"^(?P<file>[^:\n]+):(?P<line>\d+):\d+: (?P<severity>\w+): (?P<text>.*?) \[(?P<id>[\w.-]+)\]$", re.M)


def generated_sets(folder: Path) -> list[Path]:
    """Generate the C of small networks in every precision into ``folder``; the .c files."""
    import numpy as np

    from ga_nas.encoding import Architecture
    from ga_nas.estimator import FilterSettings
    from ga_nas.export.c import describe_estimator, generate, load_model
    from ga_nas.export.c.precision import PRECISIONS
    from ga_nas.models import Network, ParameterLayout, Scaler, save_network

    rng = np.random.default_rng(0)
    x = rng.uniform([-6000.0, -60.0, 2000.0], [6000.0, 60.0, 6000.0], size=(200, 3))
    shapes = {
        "derived": (("Fy_Fz", "Mz_Fz", "Fz"), ("alpha", "mu_u"), (6,), ("tanh",), "linear", FilterSettings()),
        "two_layers": (("Fy", "Mz", "Fz"), ("alpha", "mu", "mu_u"), (5, 3), ("logistic", "linear"), "tanh", None),
    }
    sources = []
    for shape, (inputs, outputs, hidden, acts, out_act, filt) in shapes.items():
        arch = Architecture(inputs, outputs, hidden, acts, out_act)
        xin = x.copy()
        if inputs[0] == "Fy_Fz":
            xin[:, 0] /= xin[:, 2]
            xin[:, 1] /= xin[:, 2]
        y = rng.uniform([-0.2] + [0.1] * (len(outputs) - 1), [0.2] + [1.0] * (len(outputs) - 1), size=(200, len(outputs)))
        out_range = {"linear": (-1.0, 1.0), "tanh": (-0.8, 0.8), "logistic": (0.1, 0.9)}[out_act]
        net = Network.from_parameters(arch, Scaler.fit("minmax", xin), Scaler.fit("minmax", y, range=out_range),
                                      rng.normal(size=ParameterLayout.of(arch).n_params))
        model = save_network(net, folder / f"model_{shape}")
        loaded = load_model(model)
        plan = describe_estimator(loaded.estimator, filt, digests=loaded.digests)
        for precision in PRECISIONS:
            name = f"est_{shape}_{precision}"
            generated = generate(plan, PRECISIONS[precision], name, version="lint")
            target = folder / name
            target.mkdir()
            for file, data in generated.files.items():
                (target / file).write_bytes(data)
            sources.append(target / f"{name}.c")
    return sources


def lint(source: Path) -> list[dict[str, str]]:
    """cppcheck's findings in the generated files of ``source`` (its caller app.c beside it)."""
    name = source.stem
    app = source.parent / "app.c"
    app.write_text(APP.format(name=name, up=name.upper()))
    command = ["cppcheck", "--addon=misra", "--std=c99", "--enable=all", "--inline-suppr", "-q",
               "--suppress=missingIncludeSystem", f"-I{source.parent}", str(source), str(app)]
    result = subprocess.run(command, capture_output=True, text=True, check=False)
    findings = [m.groupdict() for m in FINDING.finditer(result.stderr + result.stdout)]
    return [f for f in findings if Path(f["file"]).name in (source.name, f"{name}.h")]


KNOWN_BAD = "int f(int x);\nint f(int x)\n{\n    int y = x;\n    if (y > 0) {\n        goto end;\n    }\n    y = y << 2;\nend:\n    return y;\n}\n"


def add_on_works(folder: Path) -> bool:
    """The add-on reports a goto (15.1) and a shift of a signed value (10.1) in a known-bad file."""
    bad = folder / "known_bad.c"
    bad.write_text(KNOWN_BAD)
    result = subprocess.run(["cppcheck", "--addon=misra", "--std=c99", "-q", str(bad)], capture_output=True,
                            text=True, check=False)
    found = {m["id"] for m in FINDING.finditer(result.stderr + result.stdout)}
    return {"misra-c2012-15.1", "misra-c2012-10.1"} <= found


def main(argv: list[str]) -> int:
    if shutil.which("cppcheck") is None:
        print("c_export_lint: cppcheck is not installed (apt-get install cppcheck)", file=sys.stderr)
        return 2
    version = subprocess.run(["cppcheck", "--version"], capture_output=True, text=True, check=False).stdout.strip()
    with tempfile.TemporaryDirectory(prefix="ga-nas-lint-") as tmp:
        if not add_on_works(Path(tmp)):
            print("c_export_lint: the MISRA add-on found nothing in a file with known violations", file=sys.stderr)
            return 2
        sources = [Path(a) for a in argv] or generated_sets(Path(tmp))
        bad = 0
        for source in sources:
            findings = lint(source)
            rules = sorted({f["id"] for f in findings})
            unlisted = [f for f in findings if f["id"].removeprefix("misra-c2012-") not in DEVIATIONS]
            bad += len(unlisted)
            print(f"{source.name:<28} {len(findings):>3} findings  rules: {', '.join(rules) or '-'}")
            for f in unlisted:
                print(f"    {Path(f['file']).name}:{f['line']}: {f['severity']}: {f['text']} [{f['id']}]")
    listed = ", ".join(DEVIATIONS) or "none"
    print(f"{version}, MISRA C 2012 add-on; deviations allowed: {listed}; findings outside them: {bad}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
