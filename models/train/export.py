"""Exports a checkpoint to ONNX for tract (models/NETWORK_CONTRACT.md) and checks it.

    /work/venv-train/bin/python models/train/export.py --checkpoint RUN/best.pt \
        --out models/grasp_net.onnx [--data /work/data/train-v1]

Legacy TorchScript exporter at opset 17 (dynamo=False): the most reliable path in the probe
(docs/DESIGN.md §5: the dynamo exporter writes opset 18 when asked for 17 and its optimizer dropped
a +1e-8 guard). Dynamic B and N (and S1, S2 with them); K1, K2 are fixed by the checkpoint.
After export, onnxruntime is run against PyTorch on a real data batch (when --data is given) and
on random-index batches at N = 512, 720, 1024, and must agree to 1e-4 (the w100 run of train-v2
measured 3.1e-5 on the data batch). The contract version, geometry (r, K), width and parameter
count are written as ONNX metadata_props.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))

from model import CONTRACT_VERSION, INPUT_NAMES, OUTPUT_NAMES, GraspNet, parameter_count  # noqa: E402

TOLERANCE = 1e-4
DYNAMIC_AXES = {
    "xyz": {0: "B", 1: "N"},
    "normals": {0: "B", 1: "N"},
    "sa1_idx": {0: "B", 1: "S1"},
    "sa2_idx": {0: "B", 1: "S2"},
    "fp2_idx": {0: "B", 1: "S1"},
    "fp2_w": {0: "B", 1: "S1"},
    "fp1_idx": {0: "B", 1: "N"},
    "fp1_w": {0: "B", 1: "N"},
    "score": {0: "B", 1: "N"},
    "base_offset": {0: "B", 1: "N"},
    "quat": {0: "B", 1: "N"},
    "width": {0: "B", 1: "N"},
}


def load_checkpoint(path: Path) -> tuple[GraspNet, dict]:
    ckpt = torch.load(path, weights_only=False, map_location="cpu")
    model = GraspNet(**ckpt["model_config"])
    model.load_state_dict(ckpt["model"])
    model.eval()
    return model, ckpt


def random_inputs(b: int, n: int, k1: int, k2: int, seed: int) -> dict[str, torch.Tensor]:
    """Contract-shaped inputs with random in-range indices (offset per batch item) and
    normalized weights: not geometric, but exercising every op for the numerical comparison."""
    g = torch.Generator().manual_seed(seed)
    s1, s2 = n // 2, n // 8

    def idx(rows_out: int, k: int, rows_in: int) -> torch.Tensor:
        i = torch.randint(0, rows_in, (b, rows_out, k), generator=g)
        return i + (torch.arange(b) * rows_in).view(b, 1, 1)

    def weights(rows: int) -> torch.Tensor:
        w = torch.rand(b, rows, 3, generator=g) + 0.05
        return w / w.sum(-1, keepdim=True)

    n_ = torch.randn(b, n, 3, generator=g)
    return {
        "xyz": torch.randn(b, n, 3, generator=g) * 0.04,
        "normals": n_ / n_.norm(dim=-1, keepdim=True),
        "sa1_idx": idx(s1, k1, n),
        "sa2_idx": idx(s2, k2, s1),
        "fp2_idx": idx(s1, 3, s2),
        "fp2_w": weights(s1),
        "fp1_idx": idx(n, 3, s1),
        "fp1_w": weights(n),
    }


def export(model: GraspNet, path: Path, metadata: dict[str, str]) -> None:
    example = random_inputs(2, 256, model.config["k1"], model.config["k2"], seed=0)
    torch.onnx.export(
        model,
        tuple(example[k] for k in INPUT_NAMES),
        str(path),
        dynamo=False,
        opset_version=17,
        input_names=INPUT_NAMES,
        output_names=OUTPUT_NAMES,
        dynamic_axes=DYNAMIC_AXES,
        do_constant_folding=True,
    )
    proto = onnx.load(str(path))
    for key, value in metadata.items():
        entry = proto.metadata_props.add()
        entry.key, entry.value = key, value
    onnx.checker.check_model(proto)
    onnx.save(proto, str(path))


def max_difference(session: ort.InferenceSession, model: GraspNet, inputs: dict[str, torch.Tensor]) -> float:
    with torch.no_grad():
        expected = model(*(inputs[k] for k in INPUT_NAMES))
    got = session.run(OUTPUT_NAMES, {k: v.numpy() for k, v in inputs.items()})
    return max(float(np.abs(e.numpy() - o).max()) for e, o in zip(expected, got))


def check(
    path: Path,
    model: GraspNet,
    batches: list[tuple[str, dict[str, torch.Tensor]]],
    tolerance: float = TOLERANCE,
) -> dict[str, float]:
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    names_in = [i.name for i in session.get_inputs()]
    names_out = [o.name for o in session.get_outputs()]
    if names_in != INPUT_NAMES or names_out != OUTPUT_NAMES:
        raise SystemExit(f"graph names {names_in} -> {names_out}, contract {INPUT_NAMES} -> {OUTPUT_NAMES}")
    diffs = {}
    for label, inputs in batches:
        diffs[label] = max_difference(session, model, inputs)
        if not diffs[label] <= tolerance:
            raise SystemExit(f"onnxruntime vs torch on {label}: max |diff| {diffs[label]:.3g} > {tolerance}")
    return diffs


def data_batch(data_dir: str, b: int) -> dict[str, torch.Tensor]:
    from dataset import ShardSet, to_batch

    data = ShardSet(data_dir)
    inputs, _ = to_batch(data.rows(np.arange(min(b, len(data)))), data.meta)
    return inputs


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True)
    p.add_argument("--out", required=True, help="the .onnx file to write")
    p.add_argument("--data", help="shard directory for the real-batch check")
    p.add_argument("--name", default="graspd-contact-graspnet")
    p.add_argument(
        "--version",
        help="the model.version the API reports (default: <data dir name>-w<width>-e<epoch>, "
        "e.g. train-v2-w1.0-e18)",
    )
    p.add_argument(
        "--tolerance",
        type=float,
        default=TOLERANCE,
        help="max |onnxruntime - torch| allowed on every output (float32 accumulation order "
        "differs; measured 3.1e-5 on a real batch for the shipped width-1.0 model)",
    )
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    model, ckpt = load_checkpoint(Path(args.checkpoint))
    cfg = model.config
    metadata = {
        "name": args.name,
        "version": args.version
        or f"{Path(args.data).name + '-' if args.data else ''}w{cfg['width']}-e{ckpt.get('epoch')}",
        "contract_version": str(CONTRACT_VERSION),
        "r1": repr(cfg["r1"]),
        "K1": str(cfg["k1"]),
        "r2": repr(cfg["r2"]),
        "K2": str(cfg["k2"]),
        "width": repr(cfg["width"]),
        "params": str(parameter_count(model)),
        "epoch": str(ckpt.get("epoch")),
        "val": json.dumps(ckpt.get("val", {})),
        "data_meta": json.dumps(ckpt.get("data_meta", {})),
        "checkpoint_sha256": hashlib.sha256(Path(args.checkpoint).read_bytes()).hexdigest(),
        "torch": torch.__version__,
    }
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    export(model, out, metadata)
    batches = [
        (f"random N={n}", random_inputs(2, n, cfg["k1"], cfg["k2"], seed=n)) for n in (512, 720, 1024)
    ]
    if args.data:
        batches.append(("data batch B=4", data_batch(args.data, 4)))
    diffs = check(out, model, batches, args.tolerance)
    size = out.stat().st_size
    print(f"exported {out} ({size} bytes, {metadata['params']} params, opset 17)")
    for label, d in diffs.items():
        print(f"  onnxruntime vs torch, {label}: max |diff| {d:.3g} (<= {args.tolerance})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
