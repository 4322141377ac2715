"""Self-test of the trainer on synthetic contract-shaped shards (tests/synth.py).

    /work/venv-train/bin/python models/train/tests/test_train.py      (plain runner, no pytest needed)
    python -m pytest models/train/tests                                 (if pytest is installed)

Oracles: the optimized layers against their naive definitions, batch offsets against per-sample
runs, the loss's symmetry, the augmentation against rotation matrices, training + resume against
an uninterrupted run, ONNX export against PyTorch (onnxruntime, 1e-5), the fixture's size and
round trip.
"""

from __future__ import annotations

import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

import dataset  # noqa: E402
import export  # noqa: E402
import make_fixture  # noqa: E402
import synth  # noqa: E402
import train  # noqa: E402
from losses import grasp_loss, quat_angle, rz_pi  # noqa: E402
from model import INPUT_NAMES, GraspNet, SetAbstraction, SplitLinear, max_over_neighbors  # noqa: E402

torch.set_num_threads(1)


def _shards(tmp: Path, **kw) -> Path:
    root = tmp / "shards"
    synth.write_shards(root, **kw)
    return root


def test_max_over_neighbors_equals_amax():
    g = torch.Generator().manual_seed(1)
    for k in range(1, 18):
        x = torch.randn(2, 5, k, 7, generator=g)
        assert torch.equal(max_over_neighbors(x, k), x.amax(dim=2)), k


def test_split_linear_equals_linear_over_concat():
    torch.manual_seed(2)
    split = SplitLinear([4, 3, 5], 6)
    full = torch.nn.Linear(12, 6)
    with torch.no_grad():
        full.weight.copy_(torch.cat([p.weight for p in split.parts], dim=1))
        full.bias.copy_(split.parts[0].bias)
    a, b, c = torch.randn(2, 9, 4), torch.randn(2, 9, 3), torch.randn(2, 1, 5).expand(2, 9, 5)
    assert torch.allclose(split(a, b, c), full(torch.cat([a, b, c], dim=-1)), atol=1e-6)


def test_set_abstraction_equals_naive_grouping():
    """The per-point first layer must equal MLP([(p_j - p_i)/r, f_j]) over grouped neighbors."""
    torch.manual_seed(3)
    rng = np.random.default_rng(3)
    s = synth.make_sample(rng, 128, 0.02, 8, 0.04, 8, 4)
    xyz = torch.from_numpy(s["xyz"])[None]
    feat = torch.from_numpy(s["normals"])[None]
    idx = torch.from_numpy(s["sa1_idx"].astype(np.int64))[None]
    sa = SetAbstraction(3, [16, 16, 32], 0.02, 8)
    got = sa(xyz, feat, idx)
    first = torch.nn.Linear(6, 16)
    with torch.no_grad():
        first.weight.copy_(torch.cat([sa.pos.weight, sa.feat.weight], dim=1))
        first.bias.copy_(sa.feat.bias)
    centroids = xyz[:, : idx.shape[1]]
    rel = (xyz[0][idx[0]] - centroids[0][:, None, :]) / 0.02  # [S, K, 3]
    x = torch.relu(first(torch.cat([rel, feat[0][idx[0]]], dim=-1)))
    for layer in sa.grouped:
        x = torch.relu(layer(x))
    assert torch.allclose(got[0], x.amax(dim=1), atol=1e-5)


def test_batch_offsets_match_single_samples():
    with tempfile.TemporaryDirectory() as tmp:
        data = dataset.ShardSet(_shards(Path(tmp), shards=1, samples=3, n=128))
        torch.manual_seed(4)
        model = GraspNet(0.5).eval()
        with torch.no_grad():
            inputs, _ = dataset.to_batch(data.rows(np.arange(3)), data.meta)
            batched = model(*(inputs[k] for k in INPUT_NAMES))
            for b in range(3):
                single, _ = dataset.to_batch(data.rows(np.array([b])), data.meta)
                alone = model(*(single[k] for k in INPUT_NAMES))
                for x, y in zip(batched, alone):
                    assert torch.allclose(x[b], y[0], atol=1e-6)


def test_quat_angle_and_symmetry():
    angle = 0.7
    qa = torch.tensor([1.0, 0.0, 0.0, 0.0])
    qb = torch.tensor([math.cos(angle / 2), math.sin(angle / 2), 0.0, 0.0])
    assert abs(float(quat_angle(qa, qb)) - angle) < 1e-5
    assert abs(float(quat_angle(qa, -qb)) - angle) < 1e-5  # q and -q are one rotation
    # Rz(pi) of the identity is a half turn about z.
    assert torch.allclose(rz_pi(qa), torch.tensor([0.0, 0.0, 0.0, 1.0]))
    assert abs(float(quat_angle(qa, rz_pi(qa))) - math.pi) < 1e-4


def test_loss_is_symmetric_under_rz_pi_and_masks_invalid_grasps():
    with tempfile.TemporaryDirectory() as tmp:
        data = dataset.ShardSet(_shards(Path(tmp), shards=1, samples=2, n=128))
        inputs, labels = dataset.to_batch(data.rows(np.arange(2)), data.meta)
        torch.manual_seed(5)
        raw = GraspNet(0.5).forward_raw(**inputs)
        _, a = grasp_loss(raw, inputs["xyz"], labels, 2.0)
        flipped = dict(labels, quat=rz_pi(labels["quat"]))
        _, b = grasp_loss(raw, inputs["xyz"], flipped, 2.0)
        assert abs(a["pose"] - b["pose"]) < 1e-5 and a["positives"] > 0
        # Grasps beyond label_count must not count: garbage there changes nothing.
        junk = dict(labels, base=labels["base"].clone())
        g = junk["base"].shape[2]
        invalid = torch.arange(g)[None, None, :] >= labels["count"][..., None]
        junk["base"][invalid] = 0.0
        _, c = grasp_loss(raw, inputs["xyz"], junk, 2.0)
        assert abs(a["pose"] - c["pose"]) < 1e-6


def test_rotation_augmentation_is_a_rigid_motion_of_points_and_labels():
    with tempfile.TemporaryDirectory() as tmp:
        data = dataset.ShardSet(_shards(Path(tmp), shards=1, samples=2, n=64))
        raw = data.rows(np.arange(2))
        before = {k: v.copy() for k, v in raw.items()}
        angles = np.array([0.3, -1.1])
        dataset.rotate_about_camera_axis(raw, angles)
        for b, a in enumerate(angles):
            rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
            assert np.allclose(raw["xyz"][b], before["xyz"][b] @ rz.T, atol=1e-6)
            assert np.allclose(raw["label_base"][b], before["label_base"][b] @ rz.T, atol=1e-6)
            r_before = _quat_to_matrix(before["label_quat"][b, 0, 0])
            r_after = _quat_to_matrix(raw["label_quat"][b, 0, 0])
            assert np.allclose(r_after, rz @ r_before, atol=1e-5)
        for key in ("sa1_idx", "fp1_w", "label_score"):
            assert np.array_equal(raw[key], before[key])


def _quat_to_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_validation_split_holds_out_whole_scenes():
    with tempfile.TemporaryDirectory() as tmp:
        data = dataset.ShardSet(_shards(Path(tmp), shards=3, samples=4, n=64))
        tr, va = data.split(0.25, seed=0)
        assert len(tr) + len(va) == len(data) and len(va) > 0
        assert not set(data.scene[tr]) & set(data.scene[va])
        # Scene seeds per sample in meta.json (several views of one scene share a seed).
        for s in Path(tmp, "shards").glob("shard_*/scene_id.npy"):
            meta = json.loads((s.parent / "meta.json").read_text())
            meta["origins"] = [[int(i), v % 2] for v, i in enumerate(np.load(s))]
            (s.parent / "meta.json").write_text(json.dumps(meta))
            s.unlink()
        data = dataset.ShardSet(Path(tmp, "shards"))
        assert data.scene_source == ["meta.json:origins"] and len(np.unique(data.scene)) == 6
        tr, va = data.split(0.25, seed=0)
        assert not set(data.scene[tr]) & set(data.scene[va])
        # Without scene ids, whole shards are the unit.
        for s in Path(tmp, "shards").glob("shard_*/meta.json"):
            meta = json.loads(s.read_text())
            del meta["origins"]
            s.write_text(json.dumps(meta))
        data = dataset.ShardSet(Path(tmp, "shards"))
        tr, va = data.split(0.25, seed=0)
        assert data.scene_source == ["shard"] and len(va) == 4


def test_incomplete_shards_are_skipped_and_resume_keeps_its_shards():
    with tempfile.TemporaryDirectory() as tmp:
        root = _shards(Path(tmp), shards=3, samples=2, n=64)
        (root / "shard_00002" / "label_width.npy").unlink()  # still being written
        data = dataset.ShardSet(root)
        assert len(data.shards) == 2 and data.skipped and "shard_00002" in data.skipped[0]
        data = dataset.ShardSet(root, only=["shard_00001"])
        assert [s.path.name for s in data.shards] == ["shard_00001"]


def test_shard_contract_violations_are_refused():
    with tempfile.TemporaryDirectory() as tmp:
        root = _shards(Path(tmp), shards=1, samples=2, n=64)
        np.save(root / "shard_00000" / "sa1_idx.npy", np.zeros((2, 32, 16), dtype=np.int64))
        try:
            dataset.ShardSet(root)
        except dataset.ShardError as e:
            assert "sa1_idx" in str(e)
        else:
            raise AssertionError("an int64 sa1_idx.npy must be refused (contract: i32)")


def test_train_resume_export_fixture():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        root = _shards(tmp, shards=3, samples=4, n=128)
        common = ["--data", str(root), "--width", "0.5", "--batch-size", "2", "--epoch-samples", "4",
                  "--log-every", "1", "--warmup-steps", "1", "--rot-aug-deg", "10"]
        # Two epochs of 2 steps in one go ...
        assert train.main(common + ["--out", str(tmp / "a"), "--epochs", "2"]) == 0
        # ... and the same as one epoch, then --resume for the second.
        assert train.main(common + ["--out", str(tmp / "b"), "--epochs", "1"]) == 0
        assert train.main(common + ["--out", str(tmp / "b"), "--epochs", "2", "--resume"]) == 0
        a = torch.load(tmp / "a" / "last.pt", weights_only=False)
        b = torch.load(tmp / "b" / "last.pt", weights_only=False)
        assert a["epoch"] == b["epoch"] == 1 and a["step"] == b["step"] == 4
        for k in a["model"]:
            assert torch.equal(a["model"][k], b["model"][k]), k
        epochs = [json.loads(line) for line in (tmp / "b" / "epochs.jsonl").read_text().splitlines()]
        assert [e["epoch"] for e in epochs] == [0, 1]
        assert {"bce", "pose", "width", "trans_m", "rot_deg"} <= set(epochs[1]["val"])
        # Export (raises unless onnxruntime matches torch to 1e-5 at N = 512, 720, 1024 and on data).
        onnx_path = tmp / "m.onnx"
        assert export.main(["--checkpoint", str(tmp / "b" / "last.pt"), "--out", str(onnx_path),
                            "--data", str(root)]) == 0
        import onnx

        props = {p.key: p.value for p in onnx.load(str(onnx_path)).metadata_props}
        assert props["contract_version"] == "2" and props["K1"] == "16" and props["width"] == "0.5"
        # Fixture: small, and its stored outputs are what onnxruntime gives for its inputs.
        info = make_fixture.write_fixture(onnx_path, str(root), 1, tmp / "fx", require_n=None)
        assert info["bytes"] < make_fixture.MAX_BYTES
        import onnxruntime as ort

        sess = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
        feeds = {k: np.load(tmp / "fx" / "inputs" / f"{k}.npy") for k in INPUT_NAMES}
        assert feeds["sa1_idx"].dtype == np.int32 and feeds["xyz"].shape == (1, 128, 3)
        feeds = {k: v.astype(np.int64) if v.dtype == np.int32 else v for k, v in feeds.items()}
        for name, got in zip(export.OUTPUT_NAMES, sess.run(export.OUTPUT_NAMES, feeds)):
            assert np.array_equal(got, np.load(tmp / "fx" / "outputs" / f"{name}.npy")), name


def test_training_learns_the_synthetic_rule():
    """Score rule, base point, Rz(pi)-flipped orientations and width are all learnable: the
    validation terms must fall well below their first-epoch values."""
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        root = _shards(tmp, shards=3, samples=8, n=128)
        args = ["--data", str(root), "--out", str(tmp / "r"), "--width", "0.5", "--batch-size", "4",
                "--epoch-samples", "40", "--epochs", "8", "--log-every", "0", "--warmup-steps", "5",
                "--val-fraction", "0.25"]
        assert train.main(args) == 0
        epochs = [json.loads(line) for line in (tmp / "r" / "epochs.jsonl").read_text().splitlines()]
        first, last = epochs[0]["val"], epochs[-1]["val"]
        assert last["bce_plain"] < 0.6 * first["bce_plain"], (first, last)
        assert last["rot_deg"] < 0.5 * first["rot_deg"], (first, last)
        assert last["width_mae_m"] < 0.5 * first["width_mae_m"], (first, last)


def main() -> int:
    tests = [(n, f) for n, f in sorted(globals().items()) if n.startswith("test_") and callable(f)]
    failed = 0
    for name, f in tests:
        t0 = time.time()
        try:
            f()
            print(f"ok    {name} ({time.time() - t0:.1f} s)", flush=True)
        except Exception as e:  # noqa: BLE001 (a runner reports every failure)
            failed += 1
            print(f"FAIL  {name}: {type(e).__name__}: {e}", flush=True)
    print(f"{len(tests) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
