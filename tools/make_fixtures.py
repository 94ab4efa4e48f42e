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


# ---------------------------------------------------------------- PointNet++ collision net
# Written from the definitions (torch_cluster's fps/radius, PyG's NormalizeScale and PointNet
# convolution), without torch_geometric and without the C++ side's first-layer factorisation.


def normalize_scale(pos):
    """PyG NormalizeScale: centre at the mean, scale by 0.999999 / max |coordinate|."""
    pos = pos - pos.mean(dim=-2, keepdim=True)
    return pos * ((1 / pos.abs().max()) * 0.999999)


def fps(pos, ratio):
    """torch_cluster.fps(random_start=False): start at 0, take the argmax of the distance."""
    k = int(np.ceil(np.float32(pos.shape[0]) * np.float32(ratio)))
    chosen = [0]
    dist = ((pos - pos[0]) ** 2).sum(dim=1)
    for _ in range(1, k):
        i = int(torch.argmax(dist))  # first maximum on ties
        chosen.append(i)
        dist = torch.minimum(dist, ((pos - pos[i]) ** 2).sum(dim=1))
    return chosen


def ball(pos, c, r, max_neighbours):
    """torch_cluster.radius (CUDA order): the first max_neighbours points with d^2 < r^2."""
    d = ((pos - pos[c]) ** 2).sum(dim=1)
    return [j for j in range(pos.shape[0]) if d[j] < r * r][:max_neighbours]


class ReluMlp(tnn.Module):
    """Linear -> ReLU per layer (PyG's PointNet++ example MLP without BatchNorm)."""

    def __init__(self, sizes):
        super().__init__()
        self.layers = tnn.ModuleList(tnn.Linear(a, b) for a, b in zip(sizes[:-1], sizes[1:]))

    def forward(self, x):
        for layer in self.layers:
            x = torch.relu(layer(x))
        return x


class SetAbstraction(tnn.Module):
    def __init__(self, ratio, r, max_neighbours, sizes):
        super().__init__()
        self.ratio, self.r, self.max_neighbours = ratio, r, max_neighbours
        self.mlp = ReluMlp(sizes)

    def forward(self, x, pos, offsets):
        out, new_pos, new_offsets, centroids = [], [], [0], []
        for b in range(len(offsets) - 1):
            px, xx = pos[offsets[b]:offsets[b + 1]], x[offsets[b]:offsets[b + 1]]
            idx = fps(px, self.ratio)
            for c in idx:
                nb = ball(px, c, self.r, self.max_neighbours)
                msg = torch.cat([xx[nb], px[nb] - px[c]], dim=1)
                out.append(self.mlp(msg).max(dim=0).values)
            new_pos.append(px[idx])
            new_offsets.append(new_offsets[-1] + len(idx))
            centroids.append(idx)
        return torch.stack(out), torch.cat(new_pos), new_offsets, centroids


class GlobalSetAbstraction(tnn.Module):
    def __init__(self, sizes):
        super().__init__()
        self.mlp = ReluMlp(sizes)

    def forward(self, x, pos, offsets):
        h = self.mlp(torch.cat([x, pos], dim=1))
        return torch.stack([h[offsets[b]:offsets[b + 1]].max(dim=0).values
                            for b in range(len(offsets) - 1)])


class CollisionNet(tnn.Module):
    def __init__(self, c):
        super().__init__()
        mn = c["max_neighbours"]
        self.sa1 = SetAbstraction(c["sa1_ratio"], c["sa1_radius"], mn,
                                  [c["in_features"] + 3] + c["sa1_hidden"])
        self.sa2 = SetAbstraction(c["sa2_ratio"], c["sa2_radius"], mn,
                                  [c["sa1_hidden"][-1] + 3] + c["sa2_hidden"])
        self.global_sa = GlobalSetAbstraction([c["sa2_hidden"][-1] + 3] + c["global_hidden"])
        self.head = Mlp([c["global_hidden"][-1]] + c["head_hidden"] + [1])

    def forward(self, x, pos, offsets):
        x, pos, offsets, c1 = self.sa1(x, pos, offsets)
        x, pos, offsets, c2 = self.sa2(x, pos, offsets)
        return self.head(self.global_sa(x, pos, offsets)), c1, c2


def collision_config():
    """The paper's ratios and radii with narrow layers (a small fixture), and a neighbour cap
    the ~40-point clouds reach, so truncation in index order is exercised."""
    return dict(in_features=1, max_neighbours=8, sa1_ratio=0.5, sa1_radius=0.4,
                sa1_hidden=[8, 8, 16], sa2_ratio=0.25, sa2_radius=0.6, sa2_hidden=[16, 12],
                global_hidden=[16, 24], head_hidden=[16, 8])


def collision_fixture(out_dir):
    torch.manual_seed(4)
    cfg = collision_config()
    net = CollisionNet(cfg)
    t = params(net, "param")
    sizes = [(19, 21), (26, 18)]  # (moved, other) points of each pair
    xs, poss, offsets = [], [], [0]
    for b, (p0, p1) in enumerate(sizes):
        moved = torch.randn(p0, 3) * 0.04 + torch.tensor([0.1, 0.0, 0.05])
        other = torch.randn(p1, 3) * torch.tensor([0.05, 0.03, 0.04]) + \
            torch.tensor([0.1 + 0.06 * b, 0.02, 0.05])
        pos = normalize_scale(torch.cat([moved, other]))
        x = torch.cat([torch.zeros(p0, 1), torch.ones(p1, 1)])
        t.update({f"cloud{b}.moved": moved.numpy(), f"cloud{b}.other": other.numpy(),
                  f"cloud{b}.pos": pos.numpy()})
        xs.append(x)
        poss.append(pos)
        offsets.append(offsets[-1] + p0 + p1)
    targets = torch.tensor([[1.0], [0.0]])
    logits, c1, c2 = net(torch.cat(xs), torch.cat(poss), offsets)
    loss = tnn.functional.binary_cross_entropy_with_logits(logits, targets)
    loss.backward()
    t.update(grads(net))
    for b in range(len(sizes)):
        t[f"cloud{b}.sa1_centroids"] = np.array(c1[b], dtype=np.int64)
        t[f"cloud{b}.sa2_centroids"] = np.array(c2[b], dtype=np.int64)
    t.update({"logits": logits.detach().numpy(), "targets": targets.numpy(),
              "loss": np.array([loss.item()])})
    write_safetensors(os.path.join(out_dir, "collision.safetensors"), t,
                      meta("collision", 4, cfg))


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else "tests/fixtures"
    os.makedirs(out_dir, exist_ok=True)
    mlp_fixture(out_dir)
    kgnn_fixture(out_dir)
    joint_fixture(out_dir)
    collision_fixture(out_dir)
    for f in sorted(os.listdir(out_dir)):
        print(f"{out_dir}/{f}: {os.path.getsize(os.path.join(out_dir, f))} bytes")


if __name__ == "__main__":
    main()
