"""Compiling generated C with the machine's compiler, and the check driver.

The driver (:func:`driver_source`) reads samples from a file of float64 rows ``[new_series,
in[0], ..., in[N_IN-1]]`` and writes one float64 row per sample ``[status, alpha_hat,
mu_u_hat, mu_hat, mu_filtered, reliable, accepted, net[0], ...]``; a row with ``new_series``
not 0 starts a series (``<name>_init``). It streams, one sample at a time, with no dynamic
memory either.
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
from collections.abc import Sequence
from pathlib import Path

from ga_nas.errors import ConfigError

#: The flags of the check (issue 21): C99, every warning an error; no floating-point
#: contraction, so that a machine with FMA computes what the Python estimator computes.
CFLAGS: tuple[str, ...] = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-ffp-contract=off")
#: Values per output row of the driver before the network outputs.
DRIVER_FIELDS: tuple[str, ...] = (
    "status", "alpha_hat", "mu_u_hat", "mu_hat", "mu_filtered", "reliable", "accepted",
)


def compiler() -> str:
    """The C compiler: ``$CC`` or ``cc`` on the PATH; a :class:`ConfigError` if there is none."""
    name = os.environ.get("CC") or "cc"
    words = shlex.split(name)
    path = shutil.which(words[0]) if words else None
    if path is None:
        raise ConfigError(f"no C compiler: {name!r} is not on the PATH (install one, e.g. gcc, or set CC)")
    return path


def compile_c(sources: Sequence[Path], output: Path, *, flags: Sequence[str] = CFLAGS, link: bool = True,
              extra: Sequence[str] = ()) -> list[str]:
    """Compile (and link with ``-lm``) ``sources`` into ``output``; the command line. A failure
    is a :class:`ConfigError` with the compiler's first lines."""
    command = [compiler(), *flags, *([] if link else ["-c"]), *map(str, sources), "-o", str(output), *extra]
    if link:
        command.append("-lm")
    result = subprocess.run(command, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        first = " | ".join((result.stderr or result.stdout).strip().splitlines()[:3])
        raise ConfigError(f"the C compiler failed on the generated code ({' '.join(command)}): {first}")
    return command


def driver_source(name: str) -> str:
    """The check driver of the estimator ``name`` (see the module docstring)."""
    up = name.upper()
    return f"""/* ga-nas check driver for {name}: samples in, estimates out (float64 rows). */
#include <stdio.h>
#include "{name}.h"

#define N_ROW_IN (1U + {up}_N_IN)
#define N_ROW_OUT ({len(DRIVER_FIELDS)}U + {up}_N_NET_OUT)

int main(int argc, char **argv)
{{
    FILE *fin;
    FILE *fout;
    double row[N_ROW_IN];
    double res[N_ROW_OUT];
    {name}_real in[{up}_N_IN];
    {name}_state s;
    {name}_out out;
    unsigned long i;
    int status;

    if (argc != 3) {{
        fprintf(stderr, "usage: %s SAMPLES ESTIMATES\\n", argv[0]);
        return 2;
    }}
    fin = fopen(argv[1], "rb");
    fout = fopen(argv[2], "wb");
    if ((fin == NULL) || (fout == NULL)) {{
        fprintf(stderr, "cannot open %s or %s\\n", argv[1], argv[2]);
        return 2;
    }}
    {name}_init(&s);
    while (fread(row, sizeof(double), N_ROW_IN, fin) == N_ROW_IN) {{
        if (row[0] != 0.0) {{
            {name}_init(&s);
        }}
        for (i = 0U; i < {up}_N_IN; i++) {{
            in[i] = ({name}_real)row[i + 1U];
        }}
        status = {name}_step(&s, in, &out);
        res[0] = (double)status;
        res[1] = (double)out.alpha_hat;
        res[2] = (double)out.mu_u_hat;
        res[3] = (double)out.mu_hat;
        res[4] = (double)out.mu_filtered;
        res[5] = (double)out.reliable;
        res[6] = (double)out.accepted;
        for (i = 0U; i < {up}_N_NET_OUT; i++) {{
            res[{len(DRIVER_FIELDS)}U + i] = (double)out.net[i];
        }}
        if (fwrite(res, sizeof(double), N_ROW_OUT, fout) != N_ROW_OUT) {{
            fprintf(stderr, "cannot write %s\\n", argv[2]);
            return 2;
        }}
    }}
    fclose(fin);
    return (fclose(fout) == 0) ? 0 : 2;
}}
"""


__all__ = ["CFLAGS", "DRIVER_FIELDS", "compile_c", "compiler", "driver_source"]
