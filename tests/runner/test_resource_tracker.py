"""After an aborted run the resource trackers clean up what killed workers left without a word,
so the one ``ga-nas: error:`` line stays the last thing printed (issue 24: loky's warnings
followed it after a full disk)."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent("""
    import sys
    from ga_nas.runner.pool import LokyPool
    from ga_nas.testing.faults import task

    if __name__ == "__main__":
        with LokyPool(1, {"scale": 1.0}) as pool:
            assert [o.value for o in pool.map(task, [("a", ("ok", 2.0))])] == [2.0]
        from joblib.externals.loky.backend import resource_tracker
        resource_tracker.register("/ga-nas-test-leak", "semlock")  # as a worker killed by an abort leaves one
        print("ga-nas: error: the last line", file=sys.stderr)
        sys.exit(2)
""")


@pytest.mark.multiprocess
def test_the_resource_trackers_warnings_do_not_follow_the_error_line(tmp_path):
    script = tmp_path / "leak.py"
    script.write_text(SCRIPT)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr == "ga-nas: error: the last line\n"  # before: two resource_tracker UserWarnings after it
