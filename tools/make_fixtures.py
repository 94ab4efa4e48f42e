#!/usr/bin/python3
"""PyTorch reference fixtures for nerp's parity tests (tests/nn/parity_test.cpp).

An independent implementation of the same networks in PyTorch (Debian python3-torch; install
libopenblas0-pthread too: `tools/install-deps.sh --fixtures`), computed in float64, written as
safetensors with a tiny writer below (no dependency on our C++ reader being right).

Each fixture holds the inputs, the initial weights ("param.<name>"), the outputs, the gradients
("grad.<name>") and the parameters after 5 Adagrad steps ("after5.<name>"). Parameter names
follow nerp's module names, so the C++ test loads them by name.

    /usr/bin/python3 tools/make_fixtures.py tests/fixtures
"""
import itertools
import json
import os
import struct
import sys

import numpy as np
import torch
import torch.nn as tnn

torch.set_default_dtype(torch.float64)

# ---------------------------------------------------------------- safetensors writer


def write_safetensors(path, tensors, metadata):
    dtypes = {np.dtype("float64"): "F64", np.dtype("float32"): "F32", np.dtype("int64"): "I64"}
    header, blobs, offset = {}, [], 0
    for name in sorted(tensors):
        a = np.ascontiguousarray(tensors[name])
        raw = a.astype(a.dtype.newbyteorder("<")).tobytes()
        header[name] = {"dtype": dtypes[a.dtype], "shape": list(a.shape),
                        "data_offsets": [offset, offset + len(raw)]}
        blobs.append(raw)
        offset += len(raw)
    header["__metadata__"] = metadata
    h = json.dumps(header, separators=(",", ":")).encode()
    h += b" " * (-len(h) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(h)))
        f.write(h)
        for b in blobs:
            f.write(b)


# ---------------------------------------------------------------- the networks


class Mlp(tnn.Module):
    """Linear layers, ReLU between them, dropout after marked hidden layers, logits out."""

    def __init__(self, sizes, dropout_after=None, p=0.0):
        super().__init__()
        self.layers = tnn.ModuleList(tnn.Linear(a, b) for a, b in zip(sizes[:-1], sizes[1:]))
        self.dropout_after = dropout_after or [False] * (len(sizes) - 2)
        self.p = p

    def forward(self, x):
        for i, layer in enumerate(self.layers):
            x = layer(x)
            if i + 1 < len(self.layers):
                x = torch.relu(x)
                if self.dropout_after[i]:
                    x = tnn.functional.dropout(x, self.p, self.training)
        return x


class KGnnConv(tnn.Module):
    """Eq. 1: ReLU(W1 x_s + b + max over neighbours t of W2 x_t); empty neighbourhood -> 0."""

    def __init__(self, cin, cout):
        super().__init__()
        self.lin_self = tnn.Linear(cin, cout)
        self.lin_neigh = tnn.Linear(cin, cout, bias=False)

    def forward(self, x, neighbours):
        y = self.lin_neigh(x)
        agg = torch.stack([y[nb].max(dim=0).values if nb else torch.zeros(y.shape[1])
                           for nb in neighbours]) if neighbours else y[:0]
        return torch.relu(self.lin_self(x) + agg)


def structure(counts):
    """k-set structure of a batch of complete graphs, built from the definitions."""
    nodes, node_nbrs = [], []
    levels = {2: [], 3: []}
    base = 0
    for n in counts:
        ids = list(range(base, base + n))
        nodes += ids
        node_nbrs += [[j for j in ids if j != i] for i in ids]
        for k in (2, 3):
            levels[k] += [frozenset(c) for c in itertools.combinations(ids, k)]
        base += n
    out = {"n": base, "nbr1": node_nbrs}
    for k in (2, 3):
        sets = levels[k]
        out[f"members{k}"] = [sorted(s) for s in sets]
        # neighbours: the sets sharing exactly k-1 members (same graph by construction)
        out[f"nbr{k}"] = [[t for t, u in enumerate(sets) if len(s & u) == k - 1] for s in sets]
        out[f"of_node{k}"] = [[t for t, u in enumerate(sets) if i in u] for i in range(base)]
    return out


class KGnnEncoder(tnn.Module):
    def __init__(self, cin, hidden):
        super().__init__()
        self.hidden = hidden
        self.conv1 = tnn.ModuleList([KGnnConv(cin, hidden), KGnnConv(hidden, hidden)])
        self.conv2 = tnn.ModuleList([KGnnConv(hidden + 1, hidden), KGnnConv(hidden, hidden)])
        self.conv3 = tnn.ModuleList([KGnnConv(hidden + 1, hidden), KGnnConv(hidden, hidden)])
        self.readout = tnn.Linear(3 * hidden, hidden)

    def level(self, h1, st, k, convs):
        members = st[f"members{k}"]
        if not members:
            return torch.zeros(h1.shape[0], self.hidden)
        x = torch.stack([h1[m].mean(dim=0) for m in members])
        x = torch.cat([x, torch.ones(len(members), 1)], dim=1)
        for conv in convs:
            x = conv(x, st[f"nbr{k}"])
        return torch.stack([x[s].max(dim=0).values if s else torch.zeros(self.hidden)
                            for s in st[f"of_node{k}"]])

    def forward(self, x, st):
        h1 = x
        for conv in self.conv1:
            h1 = conv(h1, st["nbr1"])
        return self.readout(torch.cat([h1, self.level(h1, st, 2, self.conv2),
                                       self.level(h1, st, 3, self.conv3)], dim=1))


class NerpModel(tnn.Module):
    def __init__(self, cin, hidden, sel, delta, goal, p):
        super().__init__()
        self.encoder = KGnnEncoder(cin, hidden)
        self.selector = Mlp([hidden] + sel + [1])
        self.delta = Mlp([hidden] + delta + [3], [True] * (len(delta) - 1) + [False], p)
        self.goal = Mlp([hidden + 3] + goal + [1])

    def loss(self, x, st, counts, selected, delta_bar, goal_y):
        z = self.encoder(x, st)
        logits = self.selector(z)[:, 0]
        offsets = np.cumsum([0] + counts)
        sel_terms, rows = [], []
        for g, n in enumerate(counts):
            y = torch.zeros(n)
            y[selected[g]] = 1
            sel_terms.append(tnn.functional.binary_cross_entropy_with_logits(
                logits[offsets[g]:offsets[g] + n], y))
            rows.append(offsets[g] + selected[g])
        l_sel = torch.stack(sel_terms).mean()
        zs = z[rows]
        l_delta = (self.delta(zs) - delta_bar).norm(dim=1).mean()
        l_goal = tnn.functional.binary_cross_entropy_with_logits(
            self.goal(torch.cat([zs, delta_bar], dim=1))[:, 0], goal_y)
        return l_sel + l_delta + l_goal, l_sel, l_delta, l_goal


# ---------------------------------------------------------------- fixtures


def params(module, prefix):
    return {f"{prefix}.{k}": v.detach().numpy().copy() for k, v in module.named_parameters()}


def grads(module):
    return {f"grad.{k}": v.grad.detach().numpy().copy() for k, v in module.named_parameters()}


def adagrad_steps(module, loss_fn, steps, **opts):
    opt = torch.optim.Adagrad(module.parameters(), **opts)
    for _ in range(steps):
        opt.zero_grad()
        loss_fn().backward()
        opt.step()
    return params(module, "after5")


def meta(kind, seed, extra):
    m = {"generator": "tools/make_fixtures.py", "torch": torch.__version__, "kind": kind,
         "seed": str(seed)}
    m.update({k: json.dumps(v) for k, v in extra.items()})
    return m


def mlp_fixture(out_dir):
    torch.manual_seed(1)
    sizes = [5, 7, 6, 3]
    net = Mlp(sizes)
    x = torch.randn(4, 5, requires_grad=True)
    weights = torch.randn(4, 3)
    t = params(net, "param")
    y = net(x)
    (y * weights).sum().backward()
    t.update(grads(net))
    t.update({"x": x.detach().numpy(), "weights": weights.numpy(), "y": y.detach().numpy(),
              "grad_x": x.grad.numpy()})
    opts = dict(lr=0.05, lr_decay=0.1, weight_decay=0.01, initial_accumulator_value=0.2,
                eps=1e-10)
    t.update(adagrad_steps(net, lambda: (net(x.detach()) * weights).sum(), 5, **opts))
    write_safetensors(os.path.join(out_dir, "mlp.safetensors"), t,
                      meta("mlp", 1, {"sizes": sizes, "adagrad": opts}))


def model_config():
    return dict(cin=6, hidden=8, sel=[8, 6], delta=[8, 7, 6, 5], goal=[8, 6], p=0.5)


def graph_inputs(counts):
    total = sum(counts)
    x = torch.rand(total, 6) - 0.5
    selected = [int(torch.randint(0, n, (1,))) for n in counts]
    delta_bar = (torch.rand(len(counts), 3) - 0.5) * 0.6
    goal_y = torch.tensor([float(i % 2) for i in range(len(counts))])
    return x, selected, delta_bar, goal_y


def kgnn_fixture(out_dir):
    torch.manual_seed(2)
    counts = [1, 2, 3, 5, 4]
    enc = KGnnEncoder(6, 8)
    st = structure(counts)
    x = torch.rand(sum(counts), 6, requires_grad=True)
    weights = torch.randn(sum(counts), 8)
    t = params(enc, "param")
    z = enc(x, st)
    (z * weights).sum().backward()
    t.update(grads(enc))
    t.update({"x": x.detach().numpy(), "weights": weights.numpy(), "z": z.detach().numpy(),
              "grad_x": x.grad.numpy(), "node_counts": np.array(counts, dtype=np.int64)})
    write_safetensors(os.path.join(out_dir, "kgnn.safetensors"), t,
                      meta("kgnn", 2, {"in": 6, "hidden": 8}))


def joint_fixture(out_dir):
    torch.manual_seed(3)
    counts = [5, 3, 1, 2, 5, 4]
    cfg = model_config()
    model = NerpModel(**cfg)
    model.eval()  # dropout off: the masks of two RNGs cannot match
    st = structure(counts)
    x, selected, delta_bar, goal_y = graph_inputs(counts)
    t = params(model, "param")
    total, l_sel, l_delta, l_goal = model.loss(x, st, counts, selected, delta_bar, goal_y)
    total.backward()
    t.update(grads(model))
    t.update({"x": x.numpy(), "node_counts": np.array(counts, dtype=np.int64),
              "selected": np.array(selected, dtype=np.int64), "delta_bar": delta_bar.numpy(),
              "goal_y": goal_y.numpy()[:, None],
              "loss": np.array([total.item(), l_sel.item(), l_delta.item(), l_goal.item()])})
    t.update(adagrad_steps(model, lambda: model.loss(x, st, counts, selected, delta_bar,
                                                     goal_y)[0], 5))
    write_safetensors(os.path.join(out_dir, "joint.safetensors"), t, meta("joint", 3, cfg))


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else "tests/fixtures"
    os.makedirs(out_dir, exist_ok=True)
    mlp_fixture(out_dir)
    kgnn_fixture(out_dir)
    joint_fixture(out_dir)
    for f in sorted(os.listdir(out_dir)):
        print(f"{out_dir}/{f}: {os.path.getsize(os.path.join(out_dir, f))} bytes")


if __name__ == "__main__":
    main()
