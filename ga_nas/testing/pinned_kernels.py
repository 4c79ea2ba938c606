"""A pytest plugin: the test process computes with the kernels a ``ga-nas`` command gets.

MKL reads its reproducibility setting from the environment a process starts with
(:mod:`ga_nas.machine`), so a test process started without it would train unpinned and, on
some CPUs, see a restart trained in a batch differ in its last bits from the same restart
alone. Loaded with ``-p ga_nas.testing.pinned_kernels`` (the project's pytest settings do so),
before pytest captures output or loads a conftest, it starts the same pytest command again with
the pins when they are missing.
"""

from __future__ import annotations

from ga_nas.machine import reexec_pinned

reexec_pinned()
