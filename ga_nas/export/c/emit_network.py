"""C for one network of a plan: ``static void <p>_net<i>(const <p>_real x[], <p>_real y[])``.

Floating point (``double``, ``float``) performs the operations of
:meth:`ga_nas.estimator.LeanMLP.forward_one` in its order: ``s = x * gain + bias``, each layer's
sum as the left fold ``((w0 a0 + w1 a1) + ...) + b``, the activation as the activation table's
elementwise steps, ``y = a * gain + bias``. Fixed point runs the integer layers of
:func:`ga_nas.export.c.fixed.quantise_network`. Every array is ``static const``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ga_nas.export.c.fixed import FixedFormat, FixedNetwork, quantise_network, tanh_table
from ga_nas.export.c.plan import NetworkPlan
from ga_nas.export.c.precision import Precision

#: Numbers per line in array initialisers.
PER_LINE = 4


def array(ctype: str, name: str, values: np.ndarray, fmt: callable) -> list[str]:  # type: ignore[valid-type]
    """A ``static const`` array definition (1-D or 2-D) with ``fmt`` for each number."""
    values = np.asarray(values)
    dims = "".join(f"[{n}]" for n in values.shape)
    lines = [f"static const {ctype} {name}{dims} = {{"]
    rows = values if values.ndim == 2 else [values]
    for r, row in enumerate(rows):
        items = [fmt(v) for v in row]
        chunks = [", ".join(items[i:i + PER_LINE]) for i in range(0, len(items), PER_LINE)]
        body = (",\n" + " " * 8).join(chunks)
        sep = "," if r < len(rows) - 1 else ""
        lines.append(f"    {{ {body} }}{sep}" if values.ndim == 2 else f"    {body}")
    lines.append("};")
    return lines


def float_network(net: NetworkPlan, index: int, prefix: str, precision: Precision) -> tuple[list[str], list[str]]:
    """``(data, function)`` lines of a network in floating point."""
    real, lit = f"{prefix}_real", precision.literal
    name = f"{prefix}_net{index}"
    sizes = net.sizes
    data = array(real, f"{name}_in_gain", net.in_gain, lit) + array(real, f"{name}_in_bias", net.in_bias, lit)
    for li, layer in enumerate(net.layers):
        data += array(real, f"{name}_w{li}", layer.weight, lit) + array(real, f"{name}_b{li}", layer.bias, lit)
    data += array(real, f"{name}_out_gain", net.out_gain, lit) + array(real, f"{name}_out_bias", net.out_bias, lit)
    body = [f"static void {name}(const {real} x[{sizes[0]}], {real} y[{sizes[-1]}])", "{"]
    body += [f"    {line}" for line in data]
    data = []
    body += [f"    {real} a{li}[{n}];" for li, n in enumerate(sizes[:-1])]
    body.append(f"    {prefix}_count i;")
    if any(n > 1 for n in sizes[:-1]):
        body.append(f"    {prefix}_count k;")
    body += [f"    {real} z;", ""]
    body += [
        f"    for (i = 0U; i < {sizes[0]}U; i++) {{",
        f"        a0[i] = (x[i] * {name}_in_gain[i]) + {name}_in_bias[i];",
        "    }",
    ]
    for li, layer in enumerate(net.layers):
        n_in, n_out = sizes[li], sizes[li + 1]
        w, b = f"{name}_w{li}", f"{name}_b{li}"
        body += [f"    for (i = 0U; i < {n_out}U; i++) {{", f"        z = {w}[i][0] * a{li}[0];"]
        if n_in > 1:
            body += [f"        for (k = 1U; k < {n_in}U; k++) {{", f"            z = z + ({w}[i][k] * a{li}[k]);",
                     "        }"]
        body.append(f"        z = z + {b}[i];")
        body += [f"        {line}" for line in float_steps(layer.steps, precision)]
        if li < len(net.layers) - 1:
            body.append(f"        a{li + 1}[i] = z;")
        else:
            body.append(f"        y[i] = (z * {name}_out_gain[i]) + {name}_out_bias[i];")
        body.append("    }")
    body.append("}")
    return data, body


def float_steps(steps: Sequence[tuple[str, float | None]], precision: Precision) -> list[str]:
    """The activation table's elementwise steps on ``z``."""
    lines = []
    for op, constant in steps:
        if op == "mul":
            lines.append(f"z = z * {precision.literal(constant)};")  # type: ignore[arg-type]
        elif op == "add":
            lines.append(f"z = z + {precision.literal(constant)};")  # type: ignore[arg-type]
        elif op == "tanh":
            lines.append(f"z = {precision.math('tanh')}(z);")
        else:  # pragma: no cover - the activation table's steps are mul, add, tanh
            raise ValueError(f"no C form of the step {op!r}")
    return lines


# --------------------------------------------------------------------------- fixed point


def fixed_network(net: NetworkPlan, index: int, prefix: str, precision: Precision) -> tuple[list[str], list[str], FixedNetwork]:
    """``(data, function, quantised network)`` of a network in fixed point."""
    fmt = precision.fixed
    assert fmt is not None
    fixed = quantise_network(net, fmt)
    real, lit = f"{prefix}_real", precision.literal
    name = f"{prefix}_net{index}"
    sizes = net.sizes
    word, acc = fmt.word_type, fmt.acc_type
    data = array(real, f"{name}_in_gain", net.in_gain, lit) + array(real, f"{name}_in_bias", net.in_bias, lit)
    for li, layer in enumerate(fixed.layers):
        data += array(word, f"{name}_w{li}", layer.weight_q, lambda v: int_literal(int(v), fmt.word_bits))
        data += array(acc, f"{name}_b{li}", layer.bias_q, lambda v: int_literal(int(v), fmt.acc_bits))
    data += array(real, f"{name}_out_gain", net.out_gain, lit) + array(real, f"{name}_out_bias", net.out_bias, lit)
    body = [f"static void {name}(const {real} x[{sizes[0]}], {real} y[{sizes[-1]}])", "{"]
    body += [f"    {line}" for line in data]
    data = []
    body += [f"    {word} a{li}[{n}];" for li, n in enumerate(sizes[:-1])]
    body += [f"    {prefix}_count i;", f"    {prefix}_count k;", f"    {acc} z;", ""]
    body += [
        f"    for (i = 0U; i < {sizes[0]}U; i++) {{",
        f"        a0[i] = {prefix}_to_word((x[i] * {name}_in_gain[i]) + {name}_in_bias[i], "
        f"{lit(2.0 ** fixed.in_frac)});",
        "    }",
    ]
    for li, layer in enumerate(fixed.layers):
        n_in, n_out = sizes[li], sizes[li + 1]
        w, b = f"{name}_w{li}", f"{name}_b{li}"
        body += [f"    for (i = 0U; i < {n_out}U; i++) {{", f"        z = {b}[i];",
                 f"        for (k = 0U; k < {n_in}U; k++) {{",
                 f"            z = z + (({acc}){w}[i][k] * ({acc})a{li}[k]);", "        }"]
        body += [f"        {line}" for line in fixed_ops(layer.ops, prefix, fmt)]
        if li < len(fixed.layers) - 1:
            body.append(f"        a{li + 1}[i] = ({word})z;")
        else:
            body.append(f"        y[i] = ((({real})z * {lit(2.0 ** -layer.out_frac)}) * {name}_out_gain[i]) "
                        f"+ {name}_out_bias[i];")
        body.append("    }")
    body.append("}")
    return data, body, fixed


def fixed_ops(ops, prefix: str, fmt: FixedFormat) -> list[str]:  # type: ignore[no-untyped-def]
    """The operations of a fixed layer on ``z``."""
    lines = []
    for op in ops:
        if op.kind == "div":
            lines.append(f"z = {prefix}_div(z, {int_literal(2 ** op.value, fmt.acc_bits)});")
        elif op.kind == "mul":
            lines.append(f"z = z * {int_literal(op.value, fmt.acc_bits)};")
        elif op.kind == "add":
            lines.append(f"z = z + {int_literal(op.value, fmt.acc_bits)};")
        elif op.kind == "clamp":
            lines.append(f"z = {prefix}_clamp(z, {int_literal(op.value, fmt.acc_bits)});")
        elif op.kind == "tanh":
            lines.append(f"z = {prefix}_tanh_q(z);")
        else:  # pragma: no cover
            raise ValueError(f"unknown fixed-point operation {op.kind!r}")
    return lines


def int_literal(value: int, bits: int) -> str:
    """An integer literal of a ``bits``-wide signed type (``INT64_C`` beyond 32 bits)."""
    return f"INT64_C({value})" if bits > 32 and abs(value) > 2**31 - 1 else str(value)


def fixed_helpers(prefix: str, fmt: FixedFormat, used: set[str]) -> list[str]:
    """The shared fixed-point functions: input rounding, and those of the ``used`` operations
    (rounding division, clamp, the tanh table)."""
    word, acc, uacc, real = fmt.word_type, fmt.acc_type, fmt.uacc_type, f"{prefix}_real"
    shift = fmt.tanh_arg_frac - fmt.tanh_step_bits
    n = fmt.tanh_intervals
    unsigned = lambda v: f"UINT64_C({v})" if fmt.acc_bits > 32 else f"{v}U"  # noqa: E731
    wmax = f"{fmt.word_max}.0f"
    div = ["/* z / d rounded half away from zero (d > 0); never overflows */",
              f"static {acc} {prefix}_div({acc} z, {acc} d)", "{",
              f"    {acc} q = z / d;", f"    {acc} r = z - (q * d);", "",
              "    if ((r * 2) >= d) {", "        q = q + 1;",
              "    } else if ((r * -2) >= d) {", "        q = q - 1;", "    } else {", "        /* nearer to q */",
              "    }", "    return q;", "}", ""]
    clamp = [f"static {acc} {prefix}_clamp({acc} z, {acc} limit)", "{", f"    {acc} out = z;", "",
              "    if (z > limit) {", "        out = limit;", "    } else if (z < -limit) {", "        out = -limit;",
              "    } else {", "        /* inside */", "    }", "    return out;", "}", ""]
    table = ["    " + line for line in array(word, "table", tanh_table(fmt), lambda v: str(int(v)))]
    tanh = [f"/* tanh(x) at 2^-{fmt.frac} for x at 2^-{fmt.tanh_arg_frac}, |x| <= {8 * 2 ** fmt.tanh_arg_frac} */",
            f"static {acc} {prefix}_tanh_q({acc} x)", "{", *table, f"    {uacc} u;", f"    {uacc} i;", f"    {acc} y;", "",
              "    if (x < 0) {", f"        u = ({uacc})(-x);", "    } else {", f"        u = ({uacc})x;", "    }",
              f"    i = u >> {shift}U;", f"    if (i >= {unsigned(n)}) {{",
              f"        y = ({acc})table[{n}];", "    } else {",
              f"        {uacc} frac = u & {unsigned(2 ** shift - 1)};",
              f"        {uacc} t0 = ({uacc})table[i];",
              f"        {uacc} d = ({uacc})table[i + {unsigned(1)}] - t0;",
              f"        {uacc} r = t0 + (((d * frac) + {unsigned(2 ** (shift - 1))}) >> {shift}U);", "",
              f"        y = ({acc})r;", "    }",
              "    if (x < 0) {", "        y = -y;", "    }", "    return y;", "}", ""]
    lines = [f"/* round(s * scale) saturated to +-{fmt.word_max} */",
              f"static {word} {prefix}_to_word({real} s, {real} scale)", "{", f"    {real} t = s * scale;",
              f"    {word} q;", "", f"    if (t >= {wmax}) {{", f"        q = {fmt.word_max};",
              f"    }} else if (t <= -{wmax}) {{", f"        q = -{fmt.word_max};",
              "    } else if (t >= 0.0f) {", f"        q = ({word})(t + 0.5f);", "    } else {",
              f"        q = ({word})(t - 0.5f);", "    }", "    return q;", "}", ""]
    for kind, helper in (("div", div), ("clamp", clamp), ("tanh", tanh)):
        if kind in used:
            lines += helper
    return lines


__all__ = ["array", "fixed_helpers", "fixed_network", "float_network", "float_steps", "int_literal"]
