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
        body += [f"        {line}" for line in float_steps(layer.steps, precision, prefix)]
        if li < len(net.layers) - 1:
            body.append(f"        a{li + 1}[i] = z;")
        else:
            body.append(f"        y[i] = (z * {name}_out_gain[i]) + {name}_out_bias[i];")
        body.append("    }")
    body.append("}")
    return data, body


def float_steps(steps: Sequence[tuple[str, float | None]], precision: Precision, prefix: str) -> list[str]:
    """The activation table's elementwise steps on ``z`` (``tanh``: :func:`tanh_function`)."""
    tanh = f"{prefix}_tanh"
    lines = []
    for op, constant in steps:
        if op == "mul":
            lines.append(f"z = z * {precision.literal(constant)};")  # type: ignore[arg-type]
        elif op == "add":
            lines.append(f"z = z + {precision.literal(constant)};")  # type: ignore[arg-type]
        elif op == "tanh":
            lines.append(f"z = {tanh}(z);")
        else:  # pragma: no cover - the activation table's steps are mul, add, tanh
            raise ValueError(f"no C form of the step {op!r}")
    return lines


#: tanh(x) ~ x P(x^2) / Q(x^2) for |x| <= TANH_CLAMP (the coefficients of Eigen's float tanh, MPL-2.0)
TANH_P: tuple[float, ...] = (4.89352455891786e-03, 6.37261928875436e-04, 1.48572235717979e-05, 5.12229709037114e-08,
                             -8.60467152213735e-11, 2.00018790482477e-13, -2.76076847742355e-16)
TANH_Q: tuple[float, ...] = (4.89352518554385e-03, 2.26843463243900e-03, 1.18534705686654e-04, 1.19825839466702e-06)
TANH_CLAMP = 7.99881172180175781
#: max |tanh_function(x) - tanh(x)| over every finite float x: 4.10e-7 at x = 5.8279, measured exhaustively
#: (x86-64, SSE single precision, no contraction; odd symmetry covers x < 0)
FLOAT_TANH_BOUND = 4.2e-7


#: double: x + x^3 P(x^2) / Q(x^2) for |x| <= 0.625, else 1 - 2 / (exp(2|x|) + 1) (the forms and
#: coefficients of Cephes' tanh, relative error 2.5e-16 there); a third of glibc's tanh's time
DOUBLE_TANH_P: tuple[float, ...] = (-1.61468768441708447952e3, -9.92877231001918586564e1, -9.64399179425052238628e-1)
DOUBLE_TANH_Q: tuple[float, ...] = (4.84406305325125486048e3, 2.23548839060100448583e3, 1.12811678491632931402e2, 1.0)
#: max |double tanh - <math.h> tanh| on 4 million points of [-20, 20] (numpy's own tanh differs by as much)
DOUBLE_TANH_BOUND = 4.5e-16


def tanh_function(prefix: str, precision: Precision) -> list[str]:
    """``static <real> <p>_tanh(<real> x)``: no <math.h> tanh (glibc's goes through expm1, three
    times the time in double, ten times the instructions in float). Float: a rational
    approximation, |error| <= FLOAT_TANH_BOUND; double: Cephes' forms (one exp), |error| <=
    DOUBLE_TANH_BOUND."""
    if not precision.single:
        return _double_tanh(prefix, precision)
    lit = precision.literal
    real = f"{prefix}_real"
    return [
        f"/* tanh(x) = x P(x^2) / Q(x^2), x clamped to +-{TANH_CLAMP!r}; |error| <= {FLOAT_TANH_BOUND:g} */",
        f"static {real} {prefix}_tanh({real} x)", "{",
        f"    {real} c = x;", f"    {real} x2;", f"    {real} p;", f"    {real} q;", "",
        f"    if (c > {lit(TANH_CLAMP)}) {{", f"        c = {lit(TANH_CLAMP)};",
        f"    }} else if (c < {lit(-TANH_CLAMP)}) {{", f"        c = {lit(-TANH_CLAMP)};",
        "    } else {", "        /* inside */", "    }",
        "    x2 = c * c;", f"    p = {_horner(TANH_P, lit, 'x2')};", f"    q = {_horner(TANH_Q, lit, 'x2')};",
        "    return (c * p) / q;", "}", "",
    ]


def _horner(coefficients: tuple[float, ...], lit, variable: str) -> str:  # type: ignore[no-untyped-def]
    text = lit(coefficients[-1])
    for c in reversed(coefficients[:-1]):
        text = f"(({text} * {variable}) + {lit(c)})"
    return text


def _double_tanh(prefix: str, precision: Precision) -> list[str]:
    real, lit, m = f"{prefix}_real", precision.literal, precision.math
    return [
        "/* tanh(x): x + x^3 P(x^2) / Q(x^2) for |x| <= 0.625, 1 - 2 / (exp(2|x|) + 1) beyond; */",
        f"/* |error| <= {DOUBLE_TANH_BOUND:g} */",
        f"static {real} {prefix}_tanh({real} x)", "{",
        f"    {real} a = {m('fabs')}(x);", f"    {real} z;", "",
        f"    if (a > {lit(0.625)}) {{",
        f"        z = {lit(1.0)} - ({lit(2.0)} / ({m('exp')}({lit(2.0)} * a) + {lit(1.0)}));",
        f"        if (x < {lit(0.0)}) {{", "            z = -z;", "        }",
        "    } else {",
        f"        {real} s = x * x;",
        f"        z = x + ((x * s) * ({_horner(DOUBLE_TANH_P, lit, 's')} / {_horner(DOUBLE_TANH_Q, lit, 's')}));",
        "    }", "    return z;", "}", "",
    ]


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
            lines.append(f"z = {prefix}_shift(z, {op.value}U);")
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
    (rounding shift, clamp, the tanh table)."""
    word, acc, uacc, real = fmt.word_type, fmt.acc_type, fmt.uacc_type, f"{prefix}_real"
    shift = fmt.tanh_arg_frac - fmt.tanh_step_bits
    n = fmt.tanh_intervals
    unsigned = lambda v: f"{v}U"  # noqa: E731  (C99 gives it the first unsigned type that holds it)
    wmax = f"{fmt.word_max}.0f"
    top = unsigned(2 ** (fmt.acc_bits - 1))
    div = [f"/* z / 2^s rounded to nearest (halves up), by shifts of z + 2^{fmt.acc_bits - 1} as unsigned: no overflow, */",
           "/* no shift of a signed value (1 <= s < the accumulator's width) */",
           f"static {acc} {prefix}_shift({acc} z, {uacc} s)", "{",
           f"    {uacc} u = ({uacc})z + {top};", f"    {uacc} high = u >> s;", f"    {uacc} offset = {top} >> s;",
           f"    {uacc} half = (u >> (s - 1U)) & 1U;", "",
           f"    return (({acc})high - ({acc})offset) + ({acc})half;", "}", ""]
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


__all__ = ["DOUBLE_TANH_BOUND", "FLOAT_TANH_BOUND", "array", "fixed_helpers", "fixed_network", "float_network", "float_steps", "tanh_function",
           "int_literal"]
