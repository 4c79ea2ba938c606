"""Batched kernels of ``R`` same-shape MLPs on one split, in chunks of rows, without autograd:
forward passes, the SSE, its gradient (back-propagation) and the Gauss-Newton system
``J^T J``, ``J^T e`` (analytic back-propagation of every residual).

Notation: ``R`` networks (restarts), ``C`` rows in a chunk, ``K`` outputs; layer ``l`` has the
input ``a~_l = [a_l, 1]`` (``(R, C, I_l)``, ``I_l = n_in + 1``) and the parameter block
``B_l = [W_l | b_l]^T`` (``(R, I_l, O_l)``, :class:`~ga_nas.models.ParameterLayout`). The residual
is ``e[n, k] = y[n, k] - t[n, k]`` (scaled outputs). The Jacobian entry of residual ``(n, k)``
for parameter ``(m, i)`` of layer ``l`` is ``a~_l[n, m] * delta_l[k, n, i]``: ``delta_l[k]`` is
the sensitivity of output ``k`` to neuron ``i``'s net input, back-propagated one output at a time.

The block structure is used as follows (``H``: width of the last hidden layer, ``W_o``: the
output weights, ``(K, H)``):

* **output layer**: residual ``(n, k)`` depends only on the parameters of output neuron ``k``;
  the ``(output, output)`` block of ``J^T J`` is block-diagonal in ``k`` with blocks
  ``U_k^T U_k``, ``U_k = f_o'(z_k) * a~_o`` (one shared ``a~_o^T a~_o`` for a linear output),
  ``K`` times cheaper than the dense product; the ``(output, hidden)`` blocks are
  ``U_k^T J_h[k]``.
* **last hidden layer, linear output** (the common case): the Jacobian rows of output ``k``
  are ``W_o[k, i] * Z[n, (m, i)]`` with ``Z[n, (m, i)] = a~[n, m] f'(z_i)`` the same for every
  ``k``, so that block of ``J^T J`` is ``(Z^T Z) * (W_o^T W_o)[i, j]`` and its cross block with
  the output layer ``(a~_o^T Z) * W_o[k, i]``: ``K`` times fewer products, and no Jacobian
  is formed at all for a single hidden layer.
* **earlier hidden layers** ``l``: a dense Jacobian chunk ``(R, K*C, P_e)`` built by
  broadcasting outer products into a reused buffer, and batched products; their cross block
  with the last hidden layer (linear output) factorises as
  ``sum_n (a~_s[n, m] a~_l[n, m']) (f'_s[n, i] U[n, i, i'])``, ``U = sum_k W_o[k, i] delta_l[k]``:
  one product over ``(I_s I_l) x (H H_l)``, ``K`` times fewer than ``J_s^T J_l``.
* the symmetric grams are accumulated on the machine's gram kernel (:mod:`ga_nas.training.gram`:
  a BLAS ``syrk`` per network, or torch products of block columns of the lower triangle, about
  5/8 of the products of a full gram).

``J^T e`` comes out of the same products: each buffer carries the residuals as extra
columns, so ``[J | e]^T [J | e]`` holds ``J^T e`` in its last rows. (Besides saving a pass,
this keeps every product a matrix-matrix product: batched matrix-*vector* products take
batch-size dependent kernels, which would make a restart's result depend on its batch.)

Building the Jacobian costs ``O(K C P)`` multiplications, the products at most
``O(K C P^2)``: no ``jacfwd``/``jacrev``. Buffers are kept between calls (fresh multi-MB
allocations cost page faults on every epoch), so the tensors returned by
:meth:`BatchedMLP.system` are overwritten by the next call.
"""

from __future__ import annotations

import torch

from ga_nas.activations import activation
from ga_nas.models.functional import baddbmm_, bmm
from ga_nas.models.layout import LayerSlot, ParameterLayout
from ga_nas.training.gram import SyrkGram, add_gram_, kernel_for, lower_gram
from ga_nas.training.problem import TensorSplit

#: Largest forward pass (all layers' inputs, all chunks) that :meth:`BatchedMLP.sse` keeps for reuse.
REMEMBER_BYTES = 64 * 2**20


def workspace_bytes(layout: ParameterLayout, rows: int, itemsize: int) -> int:
    """About the scratch memory :meth:`BatchedMLP.system` needs per network for ``rows`` rows."""
    out = layout.output
    k, w, p = out.n_out, out.n_in + 1, layout.n_params
    p_hidden = out.start
    p_last = layout.hidden[-1].size if layout.hidden else 0
    width = k * (p_hidden - p_last + 1) + (p_last + k) + sum(s.n_in + 1 for s in layout.layers) + k * (w + 1)
    return itemsize * (rows * width + 3 * p * p)


class _Workspace:
    """Named scratch tensors, reused while their size, dtype and device allow. The view of a
    name's buffer for the last shape asked is kept too: a kernel asks for the same few shapes
    every epoch, and building the view costs more than some of the products it holds."""

    def __init__(self) -> None:
        self._buffers: dict[str, torch.Tensor] = {}
        self._views: dict[str, tuple[tuple[int, ...], torch.Tensor, torch.Tensor]] = {}

    def get(self, name: str, shape: tuple[int, ...], like: torch.Tensor, zero: bool = False) -> torch.Tensor:
        seen = self._views.get(name)
        buf = self._buffers.get(name)
        if (seen is not None and seen[0] == shape and seen[1] is buf and buf.dtype == like.dtype
                and buf.device == like.device):
            out = seen[2]
        else:
            numel = 1
            for s in shape:
                numel *= s
            if buf is None or buf.numel() < numel or buf.dtype != like.dtype or buf.device != like.device:
                buf = torch.empty(numel, dtype=like.dtype, device=like.device)
                self._buffers[name] = buf
            out = buf[:numel].view(shape)
            self._views[name] = (shape, buf, out)
        if zero:
            out.zero_()
        return out


class BatchedMLP:
    """Forward passes, gradients and Gauss-Newton systems of ``R`` networks on one split."""

    def __init__(self, layout: ParameterLayout, split: TensorSplit, chunk_rows: int, *,
                 gram_kernel: str | None = None) -> None:
        self.layout = layout
        #: the kernel of the symmetric products (:func:`ga_nas.training.gram.kernel_for`)
        self.gram = kernel_for(split.y, gram_kernel)
        self.split = split
        self.chunks = [
            (split.x_aug[start : start + chunk_rows], split.y[start : start + chunk_rows])
            for start in range(0, split.n, chunk_rows)
        ]
        self.n_errors = split.n_errors
        out = layout.output
        self.n_out = out.n_out
        self.out_width = out.n_in + 1
        self.p_hidden = out.start
        self.n_params = layout.n_params
        self.linear_out = activation(out.activation).derivative is None  # the identity
        # Kronecker treatment of the last hidden layer (linear output only).
        self.kron = self.linear_out and len(layout.hidden) > 0
        self.p_early = layout.hidden[-1].start if self.kron else self.p_hidden
        self.p_last = self.p_hidden - self.p_early
        self._activations_ = [activation(slot.activation).torch_ for slot in layout.layers]
        self.ws = _Workspace()
        self._remembered: tuple[torch.Tensor, int, list] | None = None

    # -- forward ------------------------------------------------------------------------
    def _forward(self, theta: torch.Tensor, x_aug: torch.Tensor) -> tuple[list[torch.Tensor], torch.Tensor]:
        """Layer inputs ``a~_l`` (``(R, C, I_l)``) and outputs ``(R, C, K)``.

        ``x_aug``: ``(C, I)`` shared by the networks, or ``(R, C, I)``."""
        r = theta.shape[0]
        a_aug = x_aug if x_aug.dim() == 3 else x_aug.unsqueeze(0).expand(r, *x_aug.shape)
        inputs = []
        a = a_aug
        last = len(self.layout.layers) - 1
        for slot, act_ in zip(self.layout.layers, self._activations_, strict=True):
            inputs.append(a_aug)
            a = act_(bmm(a_aug, self._block(theta, slot)))
            if slot.index < last:
                a_aug = torch.nn.functional.pad(a, (0, 1), value=1.0)  # [a, 1]
        return inputs, a

    def _activation_bytes(self, theta: torch.Tensor) -> int:
        width = sum(slot.n_in + 1 for slot in self.layout.layers) + self.n_out
        return theta.shape[0] * self.split.n * width * theta.element_size()

    def _derivatives(self, inputs: list[torch.Tensor], out: torch.Tensor) -> list[torch.Tensor | None]:
        """``f'(z)`` of every layer from its output (the next layer's input, without the ones)."""
        layers = self.layout.layers
        outputs = [inputs[slot.index + 1][..., :-1] for slot in layers[:-1]] + [out]
        derivatives = [activation(slot.activation).derivative for slot in layers]
        return [None if d is None else d(a) for d, a in zip(derivatives, outputs, strict=True)]

    def outputs(self, theta: torch.Tensor) -> torch.Tensor:
        """Scaled outputs ``(R, N, K)``."""
        return torch.cat([self._forward(theta, xa)[1] for xa, _ in self.chunks], dim=1)

    def sse(self, theta: torch.Tensor, remember: bool = False) -> torch.Tensor:
        """Sum of squared errors of each network, shape ``(R,)``.

        ``remember``: keep this forward pass, so that a following :meth:`system` at the same
        (unchanged) ``theta`` tensor reuses it (the LM trial step that gets accepted)."""
        total = None
        states = []
        remember = remember and self._activation_bytes(theta) <= REMEMBER_BYTES
        for xa, y in self.chunks:
            inputs, out = self._forward(theta, xa)
            e = out - y
            part = (e * e).sum(dim=(1, 2))
            total = part if total is None else total + part
            if remember:
                states.append((inputs, out))
        self._remembered = (theta, theta._version, states) if remember else None
        assert total is not None
        return total

    def _block(self, theta: torch.Tensor, slot: LayerSlot, rows: int | None = None) -> torch.Tensor:
        """``[W_l | b_l]^T`` ``(R, n_in + 1, n_out)`` of ``theta`` ``(R, P)``, or its first ``rows``
        rows, as a view: of a contiguous ``theta`` one strided view, the same one the layout's
        slice and reshape give (those two calls cost more than the small products they feed)."""
        n_rows = slot.n_in + 1 if rows is None else rows
        if theta.is_contiguous():
            return theta.as_strided((theta.shape[0], n_rows, slot.n_out), (self.n_params, slot.n_out, 1),
                                    theta.storage_offset() + slot.start)
        block = self.layout.block(theta, slot)
        return block if rows is None else block[:, :rows, :]

    def _weights_t(self, theta: torch.Tensor, slot: LayerSlot) -> torch.Tensor:
        """``W_l^T`` without the bias row, ``(R, n_in, n_out)`` (a view)."""
        return self._block(theta, slot, slot.n_in)

    def sse_and_gradient(
        self, theta: torch.Tensor, x_aug: torch.Tensor | None = None, y: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """SSE ``(R,)`` and its gradient ``2 J^T e`` ``(R, P)`` by back-propagation, on the whole
        split or on given rows (``x_aug`` ``(R, B, I)``, ``y`` ``(R, B, K)``)."""
        r = theta.shape[0]
        chunks = self.chunks if x_aug is None else [(x_aug, y)]
        sse = torch.zeros(r, dtype=theta.dtype, device=theta.device)
        grad = torch.zeros(r, self.n_params, dtype=theta.dtype, device=theta.device)
        for xa, yc in chunks:
            inputs, out = self._forward(theta, xa)
            derivs = self._derivatives(inputs, out)
            e = out - yc
            sse.add_((e * e).sum(dim=(1, 2)))
            delta = e if derivs[-1] is None else e * derivs[-1]  # (R, C, out)
            for slot in reversed(self.layout.layers):
                baddbmm_(self.layout.block(grad, slot), inputs[slot.index].transpose(1, 2), delta)
                if slot.index > 0:
                    delta = bmm(delta, self._weights_t(theta, slot).transpose(1, 2))
                    if derivs[slot.index - 1] is not None:
                        delta = delta * derivs[slot.index - 1]
        return sse, grad.mul_(2.0)

    # -- Gauss-Newton system ------------------------------------------------------------
    def system(self, theta: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """``(J^T J, J^T e, sse)``, shapes ``(R, P, P)``, ``(R, P)``, ``(R,)``, at ``theta`` ``(R, P)``."""
        r = theta.shape[0]
        k, w, pe, ps = self.n_out, self.out_width, self.p_early, self.p_last
        ws = self.ws
        acc: dict = {}
        if self.linear_out:
            if self.kron and self.gram == "syrk":
                acc["g"] = SyrkGram(ws, "g", r, w, w + ps + k, theta)  # one syrk of [a~_o | Z | e]
            elif self.kron:
                acc["oo"] = ws.get("oo", (r, w, w), theta, True)
                acc["zz"] = lower_gram(ws, "zz", r, ps, ps + k, theta, self.gram)  # [Z | e]^T [Z | e]
                acc["oz"] = ws.get("oz", (r, w, ps + k), theta, True)  # a~_o^T [Z | e]
            else:
                acc["ae"] = ws.get("ae", (r, w + k, w + k), theta, True)  # [a~_o | e]^T [a~_o | e]
            if pe:
                acc["ee"] = lower_gram(ws, "ee", r, pe, pe + 1, theta, self.gram)  # [J_e | e]^T [J_e | e]
                acc["oe"] = ws.get("oe", (r, k, w, pe + 1), theta, True)  # a~_o^T [J_e | e] per output
                if self.kron:
                    last = self.layout.hidden[-1]
                    for slot in self.layout.hidden[:-1]:  # J_s^T J_l, factorised (see _accumulate)
                        acc[f"se{slot.index}"] = ws.get(
                            f"se{slot.index}", (r, (last.n_in + 1) * (slot.n_in + 1), last.n_out * slot.n_out), theta,
                            True)
        else:
            acc["uu"] = ws.get("uu", (r * k, w + 1, w + 1), theta, True)  # [U_k | e_k]^T [U_k | e_k]
            if pe:
                acc["ee"] = lower_gram(ws, "ee", r, pe, pe + 1, theta, self.gram)
                acc["oe"] = ws.get("oe", (r * k, w + 1, pe + 1), theta, True)  # [U_k | e_k]^T [J_e | e]
        sse = torch.zeros(r, dtype=theta.dtype, device=theta.device)
        remembered = self._remembered
        self._remembered = None
        reuse = remembered is not None and remembered[0] is theta and remembered[1] == theta._version
        for i, (xa, y) in enumerate(self.chunks):
            state = remembered[2][i] if reuse else self._forward(theta, xa)
            self._accumulate(theta, xa, y, state, acc, sse)
        if "g" in acc:  # the three grams of the last layers, read from the one syrk
            g = acc.pop("g")
            acc["oo"], acc["oz"], acc["zz"] = g.acc[:, :w, :w], g.acc[:, :w, w:], g.block(w, ps)
        return self._assemble(theta, acc), self._gradient(theta, acc), sse

    def _accumulate(self, theta: torch.Tensor, xa: torch.Tensor, y: torch.Tensor, state, acc: dict,
                    sse: torch.Tensor) -> None:
        layout, ws = self.layout, self.ws
        r, c = theta.shape[0], xa.shape[0]
        k, w, pe = self.n_out, self.out_width, self.p_early
        inputs, out = state
        derivs = self._derivatives(inputs, out)
        e = out - y  # (R, C, K)
        sse.add_((e * e).sum(dim=(1, 2)))
        a_o = inputs[-1]  # (R, C, w): input of the output layer
        g = derivs[-1]  # f_o'(z) (R, C, K); None if linear
        u_aug = None
        if not self.linear_out:
            u_aug = ws.get("u", (r, k, c, w + 1), theta)
            torch.mul(g.transpose(1, 2).unsqueeze(-1), a_o.unsqueeze(1), out=u_aug[..., :w])
            u_aug[..., w] = e.transpose(1, 2)
            u_rows = u_aug.view(r * k, c, w + 1)
            add_gram_(acc["uu"], u_rows, self.gram)
        elif not self.kron:
            ae = torch.cat([a_o, e], dim=2)
            add_gram_(acc["ae"], ae, self.gram)
        elif "g" not in acc:
            add_gram_(acc["oo"], a_o, self.gram)
        if not layout.hidden:
            return
        last = layout.hidden[-1]
        d_last = derivs[last.index]
        if self.kron:
            self._last_layer_grams(theta, inputs[last.index], d_last, a_o, e, acc)
            if not pe:
                return
        w_out = self._weights_t(theta, layout.output).transpose(1, 2)  # (R, K, H)
        # dense sensitivities (R, K, C, H) of each output to the last hidden layer's net inputs
        if d_last is None:
            delta = w_out.unsqueeze(2).expand(r, k, c, last.n_out).contiguous()
        else:
            delta = w_out.unsqueeze(2) * d_last.unsqueeze(1)
        if g is not None:
            delta = delta * g.transpose(1, 2).unsqueeze(-1)
        jac = ws.get("jac", (r, k, c, pe + 1), theta)
        jac[..., pe] = e.transpose(1, 2)
        if self.kron:
            a_s, w_out_t = inputs[last.index], self._weights_t(theta, layout.output)  # (R, C, I_s), (R, H, K)
            delta = self._backprop(theta, delta, last, derivs, r, k, c)
        for slot in reversed(layout.hidden[:-1] if self.kron else layout.hidden):
            a_l = inputs[slot.index]
            block = jac[..., slot.start : slot.stop].view(r, k, c, slot.n_in + 1, slot.n_out)
            torch.mul(a_l.unsqueeze(1).unsqueeze(-1), delta.unsqueeze(3), out=block)
            if self.kron:
                # J_s^T J_l without J_s: with U[n, i, i'] = sum_k W_o[k, i] delta_l[k, n, i'],
                # (J_s^T J_l)[(m, i), (m', i')] = sum_n (a~_s[n, m] a~_l[n, m']) (d_s[n, i] U[n, i, i'])
                # : one product over (I_s I_l) x (H H_l), K times fewer than J_s^T J_l.
                u = bmm(w_out_t, delta.reshape(r, k, c * slot.n_out)).view(r, last.n_out, c, slot.n_out)
                q = u.transpose(1, 2) if d_last is None else u.transpose(1, 2) * d_last.unsqueeze(-1)
                pairs = (a_s.unsqueeze(-1) * a_l.unsqueeze(2)).reshape(r, c, -1)
                baddbmm_(acc[f"se{slot.index}"], pairs.transpose(1, 2), q.reshape(r, c, -1))
            if slot.index > 0:
                delta = self._backprop(theta, delta, slot, derivs, r, k, c)
        jac_rows = jac.view(r, k * c, pe + 1)
        acc["ee"].add_(jac_rows)
        if u_aug is None:
            acc["oe"].add_(torch.matmul(a_o.transpose(1, 2).unsqueeze(1), jac))
        else:
            baddbmm_(acc["oe"], u_aug.view(r * k, c, w + 1).transpose(1, 2), jac.view(r * k, c, pe + 1))

    def _last_layer_grams(self, theta: torch.Tensor, a_s: torch.Tensor, d_last: torch.Tensor | None,
                          a_o: torch.Tensor, e: torch.Tensor, acc: dict) -> None:
        """Add ``[Z | e]^T [Z | e]`` and ``a~_o^T [Z | e]`` (one ``syrk`` of ``[a~_o | Z | e]`` on
        that kernel), ``Z[n, (m, i)] = a~_s[n, m] f'(z_i)`` of the last hidden layer (``a_s``: its
        input ``(R, C, I)``, ``d_last``: its derivative, ``None`` if linear)."""
        last = self.layout.hidden[-1]
        r, c = a_s.shape[0], a_s.shape[1]
        k, w, ps = self.n_out, self.out_width, self.p_last
        h, i_w = last.n_out, last.n_in + 1
        if "g" in acc:  # [a~_o | Z | e] side by side, for one syrk
            aze = self.ws.get("aze", (r, c, w + ps + k), theta)
            aze[..., :w] = a_o
            ze = aze[..., w:]
        else:
            ze = self.ws.get("ze", (r, c, ps + k), theta)
        z = ze[..., :ps].view(r, c, i_w, h)
        if d_last is None:
            z.copy_(a_s.unsqueeze(-1).expand(r, c, i_w, h))
        else:
            torch.mul(a_s.unsqueeze(-1), d_last.unsqueeze(2), out=z)
        ze[..., ps:] = e
        if "g" in acc:
            acc["g"].add_(aze)
        else:
            acc["zz"].add_(ze)
            baddbmm_(acc["oz"], a_o.transpose(1, 2), ze)

    def _backprop(self, theta, delta, slot, derivs, r, k, c):
        """Sensitivities ``(R, K, C, n_in)`` to the net inputs of the layer below ``slot``."""
        w_t = self._weights_t(theta, slot)  # (R, in, out)
        delta = bmm(delta.reshape(r, k * c, slot.n_out), w_t.transpose(1, 2)).view(r, k, c, slot.n_in)
        d_prev = derivs[slot.index - 1]
        return delta * d_prev.unsqueeze(1) if d_prev is not None else delta

    def _assemble(self, theta: torch.Tensor, acc: dict) -> torch.Tensor:
        """``J^T J`` from the accumulated blocks, written into their places (the cross blocks'
        products by the output weights straight into the matrix): every entry is written but the
        off-diagonal blocks of the output layer, which alone are zeroed."""
        r = theta.shape[0]
        k, w, pe, ph, ps, p = self.n_out, self.out_width, self.p_early, self.p_hidden, self.p_last, self.n_params
        jtj = self.ws.get("jtj", (r, p, p), theta)
        # output parameters are (m, k): row m of the output block, column (output) k
        if pe:
            acc["ee"].a_block(jtj[:, :pe, :pe])
            if self.linear_out:
                cross = acc["oe"][..., :pe]  # (R, K, w, pe)
            else:
                cross = acc["oe"].view(r, k, w + 1, pe + 1)[:, :, :w, :pe]
            jtj[:, ph:, :pe].view(r, w, k, pe).copy_(cross.transpose(1, 2))
            jtj[:, :pe, ph:].copy_(jtj[:, ph:, :pe].transpose(1, 2))
        if self.kron:
            last = self.layout.hidden[-1]
            h, i_w = last.n_out, last.n_in + 1
            w_out = self._weights_t(theta, self.layout.output)  # (R, H, K)
            gram = bmm(w_out, w_out.transpose(1, 2))  # (R, H, H): (W_o^T W_o)[i, j]
            ss = jtj[:, pe:ph, pe:ph]
            acc["zz"].a_block(ss)  # Z^T Z, then times (W_o^T W_o)[i, j] in place
            ss.view(r, i_w, h, i_w, h).mul_(gram.view(r, 1, h, 1, h))
            os_ = jtj[:, ph:, pe:ph]  # (R, w k, ps): (a~_o^T Z)[m, (m', i)] W_o[k, i]
            torch.mul(acc["oz"][..., :ps].reshape(r, w, 1, i_w, h), w_out.transpose(1, 2).reshape(r, 1, k, 1, h),
                      out=os_.view(r, w, k, i_w, h))
            jtj[:, pe:ph, ph:].copy_(os_.transpose(1, 2))
            for slot in self.layout.hidden[:-1]:
                cross = acc[f"se{slot.index}"].view(r, i_w, slot.n_in + 1, h, slot.n_out).permute(0, 1, 3, 2, 4)
                place = jtj[:, pe:ph, slot.start : slot.stop]
                place.view(r, i_w, h, slot.n_in + 1, slot.n_out).copy_(cross)
                jtj[:, slot.start : slot.stop, pe:ph].copy_(place.transpose(1, 2))
            oo = acc["oo"].unsqueeze(1)
        elif self.linear_out:
            oo = acc["ae"][:, :w, :w].unsqueeze(1)
        else:
            oo = acc["uu"].view(r, k, w + 1, w + 1)[:, :, :w, :w]
        block = jtj[:, ph:, ph:]
        block.zero_()
        block = block.view(r, w, k, w, k)
        for i in range(k):
            block[:, :, i, :, i] = oo[:, 0 if self.linear_out else i]
        return jtj

    def _gradient(self, theta: torch.Tensor, acc: dict) -> torch.Tensor:
        r = theta.shape[0]
        k, w, pe, ph, ps = self.n_out, self.out_width, self.p_early, self.p_hidden, self.p_last
        grad = self.ws.get("jte", (r, self.n_params), theta)  # every entry written below
        if pe:
            grad[:, :pe] = acc["ee"].b_cross()[:, 0, :]
        if self.kron:
            last = self.layout.hidden[-1]
            w_out = self._weights_t(theta, self.layout.output)  # (R, H, K)
            ze_t = acc["zz"].b_cross().transpose(1, 2).reshape(r, last.n_in + 1, last.n_out, k)  # Z^T e
            grad[:, pe:ph] = (ze_t * w_out.unsqueeze(1)).sum(dim=3).reshape(r, ps)
            grad[:, ph:].view(r, w, k).copy_(acc["oz"][..., ps:])  # a~_o^T e, (m, k)
        elif self.linear_out:
            grad[:, ph:].view(r, w, k).copy_(acc["ae"][:, :w, w:])
        else:
            grad[:, ph:].view(r, w, k).copy_(acc["uu"].view(r, k, w + 1, w + 1)[:, :, :w, w].transpose(1, 2))
        return grad
