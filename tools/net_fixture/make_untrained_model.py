"""Test fixture for the Rust side of the network (core/src/network/model.rs): a small,
RANDOMLY INITIALISED (untrained) network that follows models/NETWORK_CONTRACT.md, exported to
ONNX, plus one input sample and onnxruntime's outputs on it.

It is NOT the shipped model (that is models/grasp_net.onnx, trained by models/train/); its only
purpose is to check that tract loads a contract-shaped graph and reproduces onnxruntime (1e-4).

    /work/venv-train/bin/python tools/net_fixture/make_untrained_model.py \
        --shard /work/data/train-v1/shard_00000 --sample 0 --out core/tests/fixtures/net

Pinned versions: tools/net_fixture/requirements.txt. Deterministic from --seed.
"""

import argparse
import os

import numpy as np
import onnx
import onnxruntime as ort
import torch
from torch import nn

CONTRACT_VERSION = 2
MAX_WIDTH = 0.085
INPUTS = ["xyz", "normals", "sa1_idx", "sa2_idx", "fp2_idx", "fp2_w", "fp1_idx", "fp1_w"]
OUTPUTS = ["score", "base_offset", "quat", "width"]


def mlp(sizes):
    layers = []
    for a, b in zip(sizes[:-1], sizes[1:]):
        layers += [nn.Linear(a, b), nn.ReLU()]
    return nn.Sequential(*layers)


def max_over_k(x):
    """Max over dim 2 (K, a power of two) as log2(K) pairwise maxima of halves: tract runs this
    far faster than a reduce (docs/DESIGN.md §5)."""
    while x.shape[2] > 1:
        h = x.shape[2] // 2
        x = torch.maximum(x[:, :, :h], x[:, :, h:])
    return x[:, :, 0]


class SetAbstraction(nn.Module):
    """Ball-query grouping with precomputed indices; the first layer is applied per point
    before grouping (W·[p_j − c, f_j] = W_p·p_j + W_f·f_j − W_p·c), then an MLP and the max."""

    def __init__(self, c_in, widths):
        super().__init__()
        self.point = nn.Linear(3 + c_in, widths[0])
        self.center = nn.Linear(3, widths[0], bias=False)
        self.rest = mlp(widths)

    def forward(self, xyz, feats, idx, centers):
        b, s, k = idx.shape
        h = self.point(torch.cat([xyz, feats], dim=-1))
        h = h.reshape(-1, h.shape[-1])[idx.reshape(-1)].reshape(b, s, k, -1)
        h = torch.relu(h - self.center(centers).unsqueeze(2))
        return max_over_k(self.rest(h))


class FeaturePropagation(nn.Module):
    def __init__(self, c_coarse, c_fine, width):
        super().__init__()
        self.coarse = nn.Linear(c_coarse, width)
        self.fine = nn.Linear(c_fine, width, bias=False)
        self.out = mlp([width, width])

    def forward(self, coarse, fine, idx, w):
        b, n, k = idx.shape
        g = coarse.reshape(-1, coarse.shape[-1])[idx.reshape(-1)].reshape(b, n, k, -1)
        interp = (g * w.unsqueeze(-1)).sum(dim=2)
        return self.out(torch.relu(self.coarse(interp) + self.fine(fine)))


class UntrainedGraspNet(nn.Module):
    def __init__(self, w=32):
        super().__init__()
        self.sa1 = SetAbstraction(3, [w, w, 2 * w])
        self.sa2 = SetAbstraction(2 * w, [2 * w, 2 * w, 4 * w])
        self.fp2 = FeaturePropagation(4 * w, 2 * w, 2 * w)
        self.fp1 = FeaturePropagation(2 * w, 6, 2 * w)
        self.head = nn.Linear(2 * w, 1 + 3 + 4 + 1)

    def forward(self, xyz, normals, sa1_idx, sa2_idx, fp2_idx, fp2_w, fp1_idx, fp1_w):
        s1, s2 = sa1_idx.shape[1], sa2_idx.shape[1]
        xyz1, xyz2 = xyz[:, :s1], xyz[:, :s2]
        f1 = self.sa1(xyz, normals, sa1_idx, xyz1)
        f2 = self.sa2(xyz1, f1, sa2_idx, xyz2)
        u1 = self.fp2(f2, f1, fp2_idx, fp2_w)
        u0 = self.fp1(u1, torch.cat([xyz, normals], dim=-1), fp1_idx, fp1_w)
        out = self.head(u0)
        score = torch.sigmoid(out[..., 0])
        base_offset = out[..., 1:4]
        q = out[..., 4:8]
        quat = q / (torch.sqrt((q * q).sum(dim=-1, keepdim=True)) + 1e-8)
        width = torch.sigmoid(out[..., 8]) * MAX_WIDTH
        return score, base_offset, quat, width


def load_sample(shard, i):
    arr = {name: np.load(os.path.join(shard, name + ".npy"))[i : i + 1] for name in INPUTS}
    for name in INPUTS:
        if name.endswith("_idx"):
            arr[name] = arr[name].astype(np.int64)  # B = 1: no batch offset to add
    return arr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shard", required=True)
    ap.add_argument("--sample", type=int, default=0)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args()
    torch.manual_seed(args.seed)
    model = UntrainedGraspNet().eval()
    params = sum(p.numel() for p in model.parameters())
    inputs = load_sample(args.shard, args.sample)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "net_untrained.onnx")
    tensors = tuple(torch.from_numpy(inputs[n]) for n in INPUTS)
    dims = {"xyz": {1: "N"}, "normals": {1: "N"}, "sa1_idx": {1: "S1"}, "sa2_idx": {1: "S2"},
            "fp2_idx": {1: "S1"}, "fp2_w": {1: "S1"}, "fp1_idx": {1: "N"}, "fp1_w": {1: "N"},
            "score": {1: "N"}, "base_offset": {1: "N"}, "quat": {1: "N"}, "width": {1: "N"}}
    torch.onnx.export(model, tensors, path, input_names=INPUTS, output_names=OUTPUTS,
                      dynamic_axes=dims, opset_version=17, dynamo=False)
    proto = onnx.load(path)
    for k, v in {"name": "grasp-net-untrained-fixture", "version": "0-untrained",
                 "contract_version": str(CONTRACT_VERSION), "params": str(params)}.items():
        entry = proto.metadata_props.add()
        entry.key, entry.value = k, v
    onnx.save(proto, path)
    sess = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
    outs = sess.run(OUTPUTS, inputs)
    with torch.no_grad():
        ref = model(*tensors)
    for name, a, b in zip(OUTPUTS, outs, ref):
        err = np.abs(a - b.numpy()).max()
        assert err < 1e-5, f"{name}: onnxruntime vs torch {err}"
    for name in INPUTS:  # indices stored as i32 (the shard dtype); the test widens them
        data = inputs[name].astype(np.int32) if name.endswith("_idx") else inputs[name]
        np.save(os.path.join(args.out, f"in_{name}.npy"), np.ascontiguousarray(data))
    for name, a in zip(OUTPUTS, outs):
        np.save(os.path.join(args.out, f"out_{name}.npy"), np.ascontiguousarray(a))
    print(f"{path}: {params} parameters, {os.path.getsize(path)} bytes")


if __name__ == "__main__":
    main()
