"""cppcheck with its MISRA C 2012 add-on over generated C (.ci/c_export_lint.py): no finding, and
the add-on does find the violations of a known-bad file (the check can fail)."""

from __future__ import annotations

import importlib.util
import shutil

import pytest
from testpaths import REPO_ROOT

pytestmark = pytest.mark.skipif(shutil.which("cppcheck") is None or shutil.which("cc") is None,
                                reason="needs cppcheck (apt-get install cppcheck) and cc")


def _script():
    spec = importlib.util.spec_from_file_location("c_export_lint", REPO_ROOT / ".ci" / "c_export_lint.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_generated_c_has_no_misra_finding_and_the_add_on_is_live(tmp_path):
    lint = _script()
    assert lint.add_on_works(tmp_path)
    sources = lint.generated_sets(tmp_path)
    assert len(sources) == 8
    q15 = next(s for s in sources if s.stem == "est_derived_q15")
    assert lint.lint(q15) == []
    # a violation written into a generated file is reported with its rule
    bad = q15.parent / "est_derived_q15.c"
    bad.write_text(bad.read_text().replace("    return status;\n}", "    goto done;\ndone:\n    return status;\n}", 1))
    assert {f["id"] for f in lint.lint(bad)} >= {"misra-c2012-15.1"}
