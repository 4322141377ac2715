"""Contract-shaped synthetic shards for the trainer's self-test (tests only: random geometry, not
training data). Geometry follows models/NETWORK_CONTRACT.md with brute-force numpy references:
FPS in prefix order, ball query nearest-first padded with the nearest, 3-NN inverse-distance
weights. Labels are random but consistent (count = 0 where score = 0, unit quaternions)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

CONTRACT_VERSION = 1


def fps_order(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Farthest point sampling of all points from a random start: the order itself is
    prefix-consistent (the first S rows are the FPS-S subset)."""
    n = len(points)
    order = np.empty(n, dtype=np.int64)
    order[0] = rng.integers(n)
    dist = np.linalg.norm(points - points[order[0]], axis=1)
    for i in range(1, n):
        order[i] = int(np.argmax(dist))
        dist = np.minimum(dist, np.linalg.norm(points - points[order[i]], axis=1))
    return order


def ball_query(centroids: np.ndarray, points: np.ndarray, radius: float, k: int) -> np.ndarray:
    """Up to k neighbors within radius, nearest first, padded by repeating the nearest."""
    d = np.linalg.norm(centroids[:, None, :] - points[None, :, :], axis=2)
    order = np.argsort(d, axis=1, kind="stable")[:, :k]
    within = np.take_along_axis(d, order, axis=1) <= radius
    # The nearest (the centroid itself) is always within the radius.
    return np.where(within, order, order[:, :1])


def three_nn(fine: np.ndarray, coarse: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    d = np.linalg.norm(fine[:, None, :] - coarse[None, :, :], axis=2)
    idx = np.argsort(d, axis=1, kind="stable")[:, :3]
    inv = 1.0 / (np.take_along_axis(d, idx, axis=1) + 1e-8)
    return idx, inv / inv.sum(axis=1, keepdims=True)


def random_quats(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    q = rng.normal(size=shape + (4,))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def make_sample(rng: np.random.Generator, n: int, r1: float, k1: int, r2: float, k2: int, g: int):
    # A noisy ellipsoid shell ~10 cm across, centered: roughly an object's scale and density.
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    pts = v * np.array([0.05, 0.035, 0.03]) + rng.normal(scale=0.001, size=(n, 3))
    order = fps_order(pts, rng)
    pts = pts[order] - pts.mean(axis=0)
    normals = v[order]  # the sphere's normals: unit vectors, enough for the self-test
    s1, s2 = n // 2, n // 8
    sample = {
        "xyz": pts.astype(np.float32),
        "normals": normals.astype(np.float32),
        "sa1_idx": ball_query(pts[:s1], pts, r1, k1),
        "sa2_idx": ball_query(pts[:s2], pts[:s1], r2, k2),
    }
    sample["fp2_idx"], sample["fp2_w"] = three_nn(pts[:s1], pts[:s2])
    sample["fp1_idx"], sample["fp1_w"] = three_nn(pts, pts[:s1])
    score = (pts[:, 0] > 0.02).astype(np.uint8)  # a learnable rule: the +x end is graspable
    count = np.where(score == 1, rng.integers(1, g + 1, size=n), 0).astype(np.uint8)
    sample["label_score"] = score
    sample["label_count"] = count
    sample["label_base"] = (pts[:, None, :] + rng.normal(scale=0.03, size=(n, g, 3))).astype(
        np.float32
    )
    sample["label_quat"] = random_quats(rng, (n, g)).astype(np.float32)
    sample["label_width"] = rng.uniform(0.01, 0.08, size=(n, g)).astype(np.float32)
    return sample


DTYPES = {
    "xyz": np.float32,
    "normals": np.float32,
    "sa1_idx": np.int32,
    "sa2_idx": np.int32,
    "fp2_idx": np.int32,
    "fp2_w": np.float32,
    "fp1_idx": np.int32,
    "fp1_w": np.float32,
    "label_score": np.uint8,
    "label_count": np.uint8,
    "label_base": np.float32,
    "label_quat": np.float32,
    "label_width": np.float32,
}


def write_shards(
    root: Path,
    shards: int = 3,
    samples: int = 4,
    n: int = 256,
    seed: int = 0,
    r1: float = 0.02,
    k1: int = 16,
    r2: float = 0.04,
    k2: int = 16,
    g: int = 4,
    scene_ids: bool = True,
) -> None:
    """Writes `shards` shard directories of `samples` samples each under `root`."""
    rng = np.random.default_rng(seed)
    for s in range(shards):
        items = [make_sample(rng, n, r1, k1, r2, k2, g) for _ in range(samples)]
        d = root / f"shard_{s:05d}"
        d.mkdir(parents=True, exist_ok=True)
        for key, dtype in DTYPES.items():
            np.save(d / f"{key}.npy", np.stack([it[key] for it in items]).astype(dtype))
        if scene_ids:
            # Two samples per scene, scenes numbered across shards.
            ids = np.arange(s * samples, (s + 1) * samples) // 2
            np.save(d / "scene_id.npy", ids.astype(np.uint64))
        meta = {
            "contract_version": CONTRACT_VERSION,
            "N": n,
            "S1": n // 2,
            "S2": n // 8,
            "r1": r1,
            "K1": k1,
            "r2": r2,
            "K2": k2,
            "G": g,
            "contact_radius": 0.005,
            "synthetic": True,
        }
        (d / "meta.json").write_text(json.dumps(meta, indent=1))
