"""Reads the Rust-written training shards (models/NETWORK_CONTRACT.md, "Training data shards") and
batches them into the graph's inputs, adding the per-batch-item index offsets (b * rows) the graph
expects (indices into the flattened batch; offsets inside the graph break tract's symbolic shapes).

Shards are memory-mapped (np.load(mmap_mode="r")); a batch copies only its own rows.
"""

from __future__ import annotations

import json
import math
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

CONTRACT_VERSION = 2
# Versions whose shards this reader understands: 2 only added rules (seeds, padding, tie order,
# label choice) to 1, the tensors are the same.
READABLE_VERSIONS = (1, 2)

# name -> (dtype, shape after M in terms of the meta's sizes)
SHARD_FILES = {
    "xyz": (np.float32, ("N", 3)),
    "normals": (np.float32, ("N", 3)),
    "sa1_idx": (np.int32, ("S1", "K1")),
    "sa2_idx": (np.int32, ("S2", "K2")),
    "fp2_idx": (np.int32, ("S1", 3)),
    "fp2_w": (np.float32, ("S1", 3)),
    "fp1_idx": (np.int32, ("N", 3)),
    "fp1_w": (np.float32, ("N", 3)),
    "label_score": (np.uint8, ("N",)),
    "label_count": (np.uint8, ("N",)),
    "label_base": (np.float32, ("N", "G", 3)),
    "label_quat": (np.float32, ("N", "G", 4)),
    "label_width": (np.float32, ("N", "G")),
}
# Which level each index array points into (its rows are offset by b * rows of that level).
INDEX_LEVEL = {"sa1_idx": "N", "sa2_idx": "S1", "fp2_idx": "S2", "fp1_idx": "S1"}
GEOMETRY_KEYS = ("contract_version", "N", "S1", "S2", "r1", "K1", "r2", "K2", "G")


class ShardError(ValueError):
    pass


@dataclass
class Shard:
    path: Path
    meta: dict
    arrays: dict
    scene: np.ndarray  # [M] scene key of each sample (for the scene-level split)
    scene_source: str

    @property
    def size(self) -> int:
        return len(self.arrays["xyz"])


def _scene_keys(path: Path, meta: dict, m: int) -> tuple[np.ndarray, str]:
    """Scene identity of each sample, so that validation holds out whole scenes. Preferred: a
    `scene_id.npy` [M] beside the arrays (the generator's scene seeds); else a per-sample list in
    meta.json; else the shard itself (the generator writes disjoint scene ranges per shard)."""
    f = path / "scene_id.npy"
    if f.exists():
        ids = np.load(f).astype(np.int64).reshape(-1)
        if len(ids) != m:
            raise ShardError(f"{f}: {len(ids)} scene ids for {m} samples")
        return ids, "scene_id.npy"
    for key in ("origins", "samples", "scene_seeds", "scene_ids"):
        seeds = meta.get(key)
        if isinstance(seeds, list) and len(seeds) == m:
            try:
                return np.array([_seed_of(x) for x in seeds], dtype=np.int64), f"meta.json:{key}"
            except (KeyError, TypeError, ValueError, IndexError):
                pass
    # Keyed by the directory name (stable whatever else is skipped); negative keys cannot collide
    # with real (non-negative) scene seeds.
    key = -1 - (zlib.crc32(path.name.encode()) & 0x7FFFFFFF)
    return np.full(m, key, dtype=np.int64), "shard"


def _seed_of(origin) -> int:
    """The scene seed of one per-sample origin entry: a seed, [seed, view], or
    {"scene_seed" | "seed": seed, ...}. Several views of one scene share the seed."""
    if isinstance(origin, dict):
        origin = origin["scene_seed"] if "scene_seed" in origin else origin["seed"]
    elif isinstance(origin, list):
        origin = origin[0]
    if isinstance(origin, bool) or not isinstance(origin, int) or origin < 0:
        raise ValueError(f"not a scene seed: {origin!r}")
    # u64 seeds: fold into the non-negative int64 range (the split only needs equality).
    return origin & 0x7FFFFFFFFFFFFFFF


def canonical_meta(meta: dict) -> dict:
    """meta.json with the geometry keys spelled as in the contract (N, S1, S2, K1, K2, G); the
    generator writes them lower-case."""
    out = dict(meta)
    for key in ("N", "S1", "S2", "K1", "K2", "G"):
        if key not in out and key.lower() in out:
            out[key] = out[key.lower()]
    return out


def load_shard(path: Path) -> Shard:
    meta = canonical_meta(json.loads((path / "meta.json").read_text()))
    version = meta.get("contract_version")
    if version not in READABLE_VERSIONS:
        raise ShardError(f"{path}: contract version {version}, trainer reads {READABLE_VERSIONS}")
    missing = [k for k in GEOMETRY_KEYS if k not in meta]
    if missing:
        raise ShardError(f"{path}/meta.json lacks {missing}")
    arrays = {}
    m = None
    for name, (dtype, dims) in SHARD_FILES.items():
        a = np.load(path / f"{name}.npy", mmap_mode="r")
        shape = tuple(meta[d] if isinstance(d, str) else d for d in dims)
        if a.dtype != np.dtype(dtype) or a.shape[1:] != shape:
            raise ShardError(
                f"{path / name}.npy: {a.dtype} {a.shape}, contract wants {np.dtype(dtype)} [M, *{shape}]"
            )
        if m is None:
            m = a.shape[0]
        elif a.shape[0] != m:
            raise ShardError(f"{path / name}.npy: {a.shape[0]} samples, xyz.npy has {m}")
        arrays[name] = a
    scene, source = _scene_keys(path, meta, m)
    return Shard(path, meta, arrays, scene, source)


class ShardSet:
    """All `shard_*` directories under `root`, with one shared geometry (N, S1, S2, r, K, G)."""

    def __init__(self, root: str | Path, only: list[str] | None = None):
        """`only`: shard directory names to use (a resumed run keeps its original shards, so its
        scene split cannot change while the generator adds shards). Shards still being written
        (missing or truncated files) are skipped and listed in `self.skipped`; contract
        violations raise."""
        root = Path(root)
        dirs = sorted(p for p in root.glob("shard_*") if (p / "meta.json").exists())
        if only is not None:
            missing = sorted(set(only) - {p.name for p in dirs})
            if missing:
                raise ShardError(f"{root}: shards {missing} are gone")
            dirs = [p for p in dirs if p.name in set(only)]
        self.shards = []
        self.skipped = []
        for p in dirs:
            try:
                self.shards.append(load_shard(p))
            except (OSError, EOFError, json.JSONDecodeError) as e:
                self.skipped.append(f"{p.name}: {type(e).__name__}: {e}")
            except ValueError as e:
                if isinstance(e, ShardError):
                    raise
                self.skipped.append(f"{p.name}: {type(e).__name__}: {e}")
        if not self.shards:
            raise ShardError(f"no complete shard_*/ under {root} (skipped: {self.skipped})")
        first = self.shards[0].meta
        for s in self.shards[1:]:
            for key in GEOMETRY_KEYS:
                if s.meta.get(key) != first.get(key):
                    raise ShardError(
                        f"{s.path}: {key} = {s.meta.get(key)}, {self.shards[0].path} has {first.get(key)}"
                    )
        self.meta = {k: first[k] for k in GEOMETRY_KEYS}
        # Global sample index -> (shard, row).
        self.locations = np.concatenate(
            [np.stack([np.full(s.size, i), np.arange(s.size)], axis=1) for i, s in enumerate(self.shards)]
        )
        self.scene = np.concatenate([s.scene for s in self.shards])
        self.scene_source = sorted({s.scene_source for s in self.shards})

    def __len__(self) -> int:
        return len(self.locations)

    def split(self, val_fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
        """Sample indices of (train, validation), holding out whole scenes: a seeded draw of
        ceil(val_fraction * scenes) scenes (at least one, and at least one left for training)."""
        scenes = np.unique(self.scene)
        if len(scenes) < 2:
            raise ShardError(
                f"cannot hold out scenes: one scene group only ({self.scene_source}); "
                "a scene_id.npy per shard or more shards are needed"
            )
        rng = np.random.default_rng(seed)
        n_val = min(len(scenes) - 1, max(1, math.ceil(val_fraction * len(scenes))))
        val_scenes = rng.permutation(scenes)[:n_val]
        is_val = np.isin(self.scene, val_scenes)
        return np.flatnonzero(~is_val), np.flatnonzero(is_val)

    def positive_fraction(self, items: np.ndarray) -> float:
        pos = 0
        total = 0
        for i in range(len(self.shards)):
            rows = self.locations[items][self.locations[items, 0] == i, 1]
            if len(rows):
                s = self.shards[i].arrays["label_score"][np.sort(rows)]
                pos += int(s.astype(np.int64).sum())
                total += s.size
        return pos / max(total, 1)

    def rows(self, items: np.ndarray) -> dict[str, np.ndarray]:
        """Raw (not offset) arrays of the given samples, stacked in the order given."""
        out = {name: [] for name in SHARD_FILES}
        for item in items:
            shard, row = self.locations[item]
            arrays = self.shards[shard].arrays
            for name in SHARD_FILES:
                out[name].append(arrays[name][row])
        return {name: np.stack(v) for name, v in out.items()}


def rotate_about_camera_axis(batch: dict[str, np.ndarray], angles: np.ndarray) -> None:
    """In place: rotate each sample by its angle about the camera's optical axis through the
    centroid (xyz is centered). Rigid motion keeps every distance, hence every Rust-computed
    index and weight, valid; labels rotate with the points (q -> q_z * q)."""
    c, s = np.cos(angles), np.sin(angles)
    rot = np.zeros((len(angles), 3, 3), dtype=np.float32)
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = c, -s, s, c, 1.0
    for key, eq in (("xyz", "bij,bnj->bni"), ("normals", "bij,bnj->bni"), ("label_base", "bij,bngj->bngi")):
        batch[key] = np.einsum(eq, rot, batch[key]).astype(np.float32)
    qz = np.stack([np.cos(angles / 2), 0 * angles, 0 * angles, np.sin(angles / 2)], axis=1)
    batch["label_quat"] = quat_mul_np(qz[:, None, None, :], batch["label_quat"]).astype(np.float32)


def quat_mul_np(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (w, x, y, z) quaternions, broadcasting."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def to_batch(raw: dict[str, np.ndarray], meta: dict) -> tuple[dict[str, torch.Tensor], dict[str, torch.Tensor]]:
    """Graph inputs (int64 indices offset by b * rows of their level) and labels as tensors."""
    b = len(raw["xyz"])
    inputs = {}
    for name in ("xyz", "normals", "sa1_idx", "sa2_idx", "fp2_idx", "fp2_w", "fp1_idx", "fp1_w"):
        a = raw[name]
        if name in INDEX_LEVEL:
            rows = meta[INDEX_LEVEL[name]]
            a = a.astype(np.int64) + (np.arange(b, dtype=np.int64) * rows).reshape(b, 1, 1)
        inputs[name] = torch.from_numpy(np.ascontiguousarray(a))
    labels = {
        "score": torch.from_numpy(raw["label_score"].astype(np.float32)),
        "count": torch.from_numpy(raw["label_count"].astype(np.int64)),
        "base": torch.from_numpy(np.ascontiguousarray(raw["label_base"])),
        "quat": torch.from_numpy(np.ascontiguousarray(raw["label_quat"])),
        "width": torch.from_numpy(np.ascontiguousarray(raw["label_width"])),
    }
    return inputs, labels


def check_indices(raw: dict[str, np.ndarray], meta: dict) -> None:
    """Raises unless every per-sample index lies in its level's row range (cheap, run once per
    shard file set at start-up on a few samples)."""
    for name, level in INDEX_LEVEL.items():
        a = raw[name]
        if a.min() < 0 or a.max() >= meta[level]:
            raise ShardError(f"{name}: indices in [{a.min()}, {a.max()}], rows {meta[level]}")
