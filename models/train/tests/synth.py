"""Contract-shaped synthetic shards for the trainer's self-test (tests only: random geometry, not
training data). Geometry follows models/NETWORK_CONTRACT.md with brute-force numpy references:
FPS in prefix order, ball query nearest-first padded with the nearest, 3-NN inverse-distance
weights. Labels are random but consistent (count = 0 where score = 0, unit quaternions)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

CONTRACT_VERSION = 2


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
    # Learnable labels: the +x end is graspable; the grasp approaches along -normal with its base
    # 5 cm out along the normal, width grows with y. Label copies are randomly turned by Rz(pi)
    # (the same grasp) and the padding slots hold noise that the loss must ignore.
    score = (pts[:, 0] > 0.02).astype(np.uint8)
    count = np.where(score == 1, rng.integers(1, g + 1, size=n), 0).astype(np.uint8)
    quat = np.repeat(approach_quats(-normals)[:, None, :], g, axis=1)
    flip = rng.random((n, g)) < 0.5
    w, x, y, z = np.moveaxis(quat, -1, 0)
    quat = np.where(flip[..., None], np.stack([-z, y, -x, w], axis=-1), quat)
    base = np.repeat((pts + 0.05 * normals)[:, None, :], g, axis=1)
    width = np.repeat((0.04 + 0.4 * pts[:, 1])[:, None], g, axis=1)
    pad = np.arange(g)[None, :] >= count[:, None]
    base[pad] += rng.normal(scale=0.05, size=(int(pad.sum()), 3))
    quat[pad] = random_quats(rng, (int(pad.sum()),))
    sample["label_score"] = score
    sample["label_count"] = count
    sample["label_base"] = base.astype(np.float32)
    sample["label_quat"] = quat.astype(np.float32)
    sample["label_width"] = np.clip(width, 0.005, 0.08).astype(np.float32)
    return sample


def approach_quats(z: np.ndarray) -> np.ndarray:
    """(w, x, y, z) quaternions of frames whose z axis is `z` (unit rows) and whose x axis is
    the component of world y orthogonal to it (world x where z is along y)."""
    ref = np.where(np.abs(z[:, 1:2]) > 0.9, np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    x = ref - z * (ref * z).sum(1, keepdims=True)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    m = np.stack([x, y, z], axis=2)  # columns
    return matrix_to_quat(m)


def matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """Rotation matrices [n, 3, 3] to (w, x, y, z), numerically safe branch per row."""
    out = np.empty((len(m), 4))
    for i, r in enumerate(m):
        t = np.trace(r)
        if t > 0:
            s = 2.0 * np.sqrt(1.0 + t)
            q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
        else:
            a = int(np.argmax(np.diag(r)))
            b, c = (a + 1) % 3, (a + 2) % 3
            s = 2.0 * np.sqrt(1.0 + r[a, a] - r[b, b] - r[c, c])
            q = [0.0] * 4
            q[0] = (r[c, b] - r[b, c]) / s
            q[1 + a] = 0.25 * s
            q[1 + b] = (r[b, a] + r[a, b]) / s
            q[1 + c] = (r[c, a] + r[a, c]) / s
        out[i] = q
    return out / np.linalg.norm(out, axis=1, keepdims=True)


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
        # Keys spelled as the Rust generator writes them (lower case).
        meta = {
            "contract_version": CONTRACT_VERSION,
            "n": n,
            "s1": n // 2,
            "s2": n // 8,
            "r1": r1,
            "k1": k1,
            "r2": r2,
            "k2": k2,
            "g": g,
            "contact_radius": 0.005,
            "synthetic": True,
        }
        (d / "meta.json").write_text(json.dumps(meta, indent=1))
