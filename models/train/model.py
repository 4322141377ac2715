"""The optimized Contact-GraspNet of the paper (§2.1, eqs. 2.5-2.7, Fig. 3), as plain tensor ops.

Geometry (FPS, ball query, 3-NN) is computed in Rust and fed as inputs (models/NETWORK_CONTRACT.md);
this graph only gathers, multiplies and pools, which is what tract runs well
(docs/DESIGN.md §5). Shapes, with c(x) = the width-scaled channel count:

    xyz, normals [B, N, 3]
    SA1  (eq. 2.6, r1, K1): N -> S1 = N/2 centroids, MLP (c64, c64, 128), max over K1 -> [B, S1, 128]
         (the paper's encoder output, eq. 2.7: 512 x 128 at N = 1024)
    SA2  (r2, K2):          S1 -> S2 = N/8 centroids, MLP (c128, c256), max over K2 -> [B, S2, c256]
    global: Linear c256 + max over S2 -> [B, 1, c256]
    FP2  3-NN interpolation S2 -> S1, + SA1 skip + global, MLP (c256, 128) -> [B, S1, 128]
    FP1  3-NN interpolation S1 -> N, + (xyz, normals) skip, MLP (c128, 64) -> [B, N, 64] (eq. 2.7)
    heads (per point, c64 hidden): score (sigmoid), base_offset, quat (unit), width (sigmoid x 0.085)

Measured advice followed (docs/DESIGN.md §5): neighbor max-pool as log2(K) pairwise maximums of
halves; a Linear over [global || per-point] (and over any concatenation) split into added Linears;
no batch offsets inside the graph (indices arrive offset into the flattened batch); the first SA
linear layer applied per point before grouping, where it is exact:
W.[(p_j - p_i)/r, f_j] + b = (W_x.p_j/r + W_f.f_j + b) - W_x.p_i/r.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

CONTRACT_VERSION = 2
# Default gripper max opening (docs/DESIGN.md §2): the width head is sigmoid x this.
MAX_WIDTH = 0.085
# Output scale of base_offset (m): the base point is 0.035 m behind the TCP, which sits between
# fingers up to 0.0425 m away, so offsets are a few centimeters; the head predicts offset / 0.05.
OFFSET_SCALE = 0.05
# Scale of centered absolute coordinates fed to FP1's skip path (objects are ~0.1 m across).
XYZ_SCALE = 0.1

INPUT_NAMES = ["xyz", "normals", "sa1_idx", "sa2_idx", "fp2_idx", "fp2_w", "fp1_idx", "fp1_w"]
OUTPUT_NAMES = ["score", "base_offset", "quat", "width"]


def channels(base: int, width: float) -> int:
    """Width-scaled channel count (the paper's channel pruning), at least 8."""
    return max(8, int(round(base * width)))


class SplitLinear(nn.Module):
    """One Linear over the concatenation of its inputs, stored and applied as a sum of per-input
    Linears (one bias): identical maths, but no Concat and no broadcast-then-concat, which tract's
    declutter pass fails to load (docs/DESIGN.md §5)."""

    def __init__(self, in_sizes: list[int], out_size: int):
        super().__init__()
        self.parts = nn.ModuleList(
            nn.Linear(n, out_size, bias=(i == 0)) for i, n in enumerate(in_sizes)
        )

    def forward(self, *inputs: torch.Tensor) -> torch.Tensor:
        out = self.parts[0](inputs[0])
        for part, x in zip(self.parts[1:], inputs[1:]):
            out = out + part(x)
        return out


def gather_rows(table: torch.Tensor, idx: torch.Tensor, c: int) -> torch.Tensor:
    """Rows of `table` [B, R, c] flattened to [B*R, c] at `idx` (any shape, already offset into the
    flattened batch): one ONNX Reshape (to the constant [-1, c]; `c` is a Python int so that no
    Shape op is traced) + Gather(axis 0), result idx.shape + [c]."""
    return F.embedding(idx, table.reshape(-1, c))


def max_over_neighbors(x: torch.Tensor, k: int) -> torch.Tensor:
    """Max over dim 2 (the K neighbors) of [B, S, K, C] as pairwise maximums of halves (log2 K
    Max ops instead of one ReduceMax: 35-40% faster in tract, docs/DESIGN.md §5). For odd sizes the
    halves overlap by one row, which max tolerates. `k` is a Python int (fixed in the graph)."""
    while k > 1:
        h = (k + 1) // 2
        x = torch.maximum(x[:, :, :h], x[:, :, k - h :])
        k = h
    return x[:, :, 0]


def interpolate(coarse: torch.Tensor, idx: torch.Tensor, w: torch.Tensor, c: int) -> torch.Tensor:
    """Feature propagation: inverse-distance weighted sum of the 3 nearest coarse points' features
    (weights computed in Rust, NETWORK_CONTRACT.md). coarse [B, Rc, c], idx/w [B, Rf, 3]."""
    g = gather_rows(coarse, idx, c)  # [B, Rf, 3, c]
    return (g * w.unsqueeze(-1)).sum(dim=2)


class SetAbstraction(nn.Module):
    """PointNet++ set abstraction (eq. 2.6): for each centroid i, MLP over its ball-query
    neighbors j of [(p_j - p_i) / r, f_j], then max over the neighbors. The first layer runs per
    input point before grouping (exact, see the module docstring)."""

    def __init__(self, feat_in: int, mlp: list[int], radius: float, k: int):
        super().__init__()
        self.inv_radius = 1.0 / radius
        self.k = k
        self.c0 = mlp[0]
        self.pos = nn.Linear(3, mlp[0], bias=False)
        self.feat = nn.Linear(feat_in, mlp[0], bias=True)
        self.grouped = nn.ModuleList(nn.Linear(a, b) for a, b in zip(mlp[:-1], mlp[1:]))

    def forward(self, xyz: torch.Tensor, feat: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
        # xyz [B, R, 3] input points whose first S rows are the centroids (FPS prefix order);
        # feat [B, R, F]; idx [B, S, K] into B*R.
        p = self.pos(xyz * self.inv_radius)
        per_point = p + self.feat(feat)
        centroid = p[:, : idx.shape[1]].unsqueeze(2)  # [B, S, 1, C]
        x = F.relu(gather_rows(per_point, idx, self.c0) - centroid)  # [B, S, K, C]
        for layer in self.grouped:
            x = F.relu(layer(x))
        if self.training:
            # Same values; max-with-indices has a cheap backward (a scatter), while the tree of
            # torch.maximum builds tie masks at every level (~40% of a training step, measured).
            return x.max(dim=2).values
        return max_over_neighbors(x, self.k)


class Head(nn.Module):
    def __init__(self, c_in: int, hidden: int, c_out: int):
        super().__init__()
        self.hidden = nn.Linear(c_in, hidden)
        self.out = nn.Linear(hidden, c_out)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.out(F.relu(self.hidden(x)))


class GraspNet(nn.Module):
    """Per-point grasp prediction. `forward` takes the contract's eight inputs and returns the
    contract's four outputs; `forward_raw` returns the score and width as logits for the loss."""

    def __init__(
        self,
        width: float = 1.0,
        k1: int = 16,
        k2: int = 16,
        r1: float = 0.02,
        r2: float = 0.04,
    ):
        super().__init__()
        self.config = {"width": width, "k1": k1, "k2": k2, "r1": r1, "r2": r2}
        c = lambda base: channels(base, width)  # noqa: E731
        enc = self.enc = 128  # eq. 2.7: the encoder output is S1 x 128 at every width
        dec = 64  # eq. 2.7: the decoder output is N x 64 at every width
        self.sa1 = SetAbstraction(3, [c(64), c(64), enc], r1, k1)
        self.sa2 = SetAbstraction(enc, [c(128), c(256)], r2, k2)
        self.c_sa2 = c(256)
        self.global_mlp = nn.Linear(c(256), c(256))
        self.fp2 = SplitLinear([c(256), enc, c(256)], c(256))
        self.fp2_out = nn.Linear(c(256), enc)
        self.fp1 = SplitLinear([enc, 3, 3], c(128))
        self.fp1_out = nn.Linear(c(128), dec)
        self.score_head = Head(dec, c(64), 1)
        self.offset_head = Head(dec, c(64), 3)
        self.quat_head = Head(dec, c(64), 4)
        self.width_head = Head(dec, c(64), 1)
        with torch.no_grad():
            # Start near the identity rotation so early normalization never sees a ~0 vector.
            self.quat_head.out.bias.copy_(torch.tensor([1.0, 0.0, 0.0, 0.0]))

    def forward_raw(
        self,
        xyz: torch.Tensor,
        normals: torch.Tensor,
        sa1_idx: torch.Tensor,
        sa2_idx: torch.Tensor,
        fp2_idx: torch.Tensor,
        fp2_w: torch.Tensor,
        fp1_idx: torch.Tensor,
        fp1_w: torch.Tensor,
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        f1 = self.sa1(xyz, normals, sa1_idx)  # [B, S1, 128]
        xyz1 = xyz[:, : sa1_idx.shape[1]]  # SA1 centroids = FPS prefix (contract)
        f2 = self.sa2(xyz1, f1, sa2_idx)  # [B, S2, c256]
        glob = torch.amax(F.relu(self.global_mlp(f2)), dim=1, keepdim=True)  # [B, 1, c256]
        d1 = F.relu(self.fp2(interpolate(f2, fp2_idx, fp2_w, self.c_sa2), f1, glob))
        d1 = F.relu(self.fp2_out(d1))  # [B, S1, 128]
        d0 = F.relu(self.fp1(interpolate(d1, fp1_idx, fp1_w, self.enc), xyz * (1.0 / XYZ_SCALE), normals))
        d0 = F.relu(self.fp1_out(d0))  # [B, N, 64]
        score_logit = self.score_head(d0).squeeze(-1)
        base_offset = self.offset_head(d0) * OFFSET_SCALE
        q = self.quat_head(d0)
        quat = q / torch.sqrt((q * q).sum(dim=-1, keepdim=True) + 1e-12)
        width_logit = self.width_head(d0).squeeze(-1)
        return score_logit, base_offset, quat, width_logit

    def forward(
        self,
        xyz: torch.Tensor,
        normals: torch.Tensor,
        sa1_idx: torch.Tensor,
        sa2_idx: torch.Tensor,
        fp2_idx: torch.Tensor,
        fp2_w: torch.Tensor,
        fp1_idx: torch.Tensor,
        fp1_w: torch.Tensor,
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        score_logit, base_offset, quat, width_logit = self.forward_raw(
            xyz, normals, sa1_idx, sa2_idx, fp2_idx, fp2_w, fp1_idx, fp1_w
        )
        return (
            torch.sigmoid(score_logit),
            base_offset,
            quat,
            torch.sigmoid(width_logit) * MAX_WIDTH,
        )


def parameter_count(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
