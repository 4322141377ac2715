"""Writes the network golden fixture: one data sample's graph inputs at N = 1024 and
onnxruntime's outputs for a given ONNX model, so that a Rust test can run the same model through
tract and compare (tolerance 1e-4).

    /work/venv-train/bin/python models/train/make_fixture.py --model models/grasp_net.onnx \
        --data /work/data/train-v1 [--sample 0] [--out core/tests/fixtures/network]

Layout (names exactly the contract's tensor names, .npy format 1.0, little-endian, C order):
    OUT/inputs/{xyz,normals,sa1_idx,sa2_idx,fp2_idx,fp2_w,fp1_idx,fp1_w}.npy   B = 1
        (indices stored as int32 like the shards, so core/src/network/npy.rs reads them as they are;
        the graph takes them as int64: widen before feeding)
    OUT/outputs/{score,base_offset,quat,width}.npy                               float32
    OUT/fixture.json   contract version, model file name and sha256, sample source, shapes,
                       tolerance
The fixture belongs to one model file: regenerate it whenever the shipped model changes (the Rust
test should check model_sha256 first, so a stale fixture fails with a clear message).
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

sys.path.insert(0, str(Path(__file__).resolve().parent))

from dataset import ShardSet, to_batch  # noqa: E402
from model import CONTRACT_VERSION, INPUT_NAMES, OUTPUT_NAMES  # noqa: E402

TOLERANCE = 1e-4
MAX_BYTES = 1 << 20  # committed fixtures stay under 1 MB


def write_fixture(model: Path, data_dir: str, sample: int, out: Path, require_n: int | None) -> dict:
    data = ShardSet(data_dir)
    if require_n is not None and data.meta["N"] != require_n:
        raise SystemExit(f"{data_dir}: N = {data.meta['N']}, the fixture needs N = {require_n}")
    inputs, _ = to_batch(data.rows(np.array([sample])), data.meta)
    feeds = {k: inputs[k].numpy() for k in INPUT_NAMES}
    session = ort.InferenceSession(str(model), providers=["CPUExecutionProvider"])
    outputs = dict(zip(OUTPUT_NAMES, session.run(OUTPUT_NAMES, feeds)))
    (out / "inputs").mkdir(parents=True, exist_ok=True)
    (out / "outputs").mkdir(parents=True, exist_ok=True)
    for name, a in feeds.items():
        stored = a.astype(np.int32) if a.dtype == np.int64 else a
        np.save(out / "inputs" / f"{name}.npy", np.ascontiguousarray(stored))
    for name, a in outputs.items():
        np.save(out / "outputs" / f"{name}.npy", np.ascontiguousarray(a.astype(np.float32)))
    shard, row = data.locations[sample]
    props = {p.key: p.value for p in onnx.load(str(model)).metadata_props}
    info = {
        "contract_version": CONTRACT_VERSION,
        "model_file": model.name,
        "model_sha256": hashlib.sha256(model.read_bytes()).hexdigest(),
        "model_metadata": {k: props[k] for k in ("name", "width", "params", "epoch", "K1", "K2") if k in props},
        "reference": f"onnxruntime {ort.__version__}, CPUExecutionProvider",
        "tolerance_abs": TOLERANCE,
        "source": {"shards": data_dir, "shard": data.shards[shard].path.name, "row": int(row)},
        "data_meta": data.meta,
        "inputs": {
            k: {
                "graph_dtype": str(v.dtype),
                "stored_dtype": "int32" if v.dtype == np.int64 else str(v.dtype),
                "shape": list(v.shape),
            }
            for k, v in feeds.items()
        },
        "outputs": {k: {"dtype": "float32", "shape": list(v.shape)} for k, v in outputs.items()},
    }
    (out / "fixture.json").write_text(json.dumps(info, indent=1) + "\n")
    total = sum(f.stat().st_size for f in out.rglob("*") if f.is_file())
    if total > MAX_BYTES:
        raise SystemExit(f"fixture under {out} is {total} bytes, over the {MAX_BYTES}-byte budget")
    info["bytes"] = total
    return info


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", required=True)
    p.add_argument("--data", required=True)
    p.add_argument("--sample", type=int, default=0, help="global sample index in the shard set")
    p.add_argument("--out", default="core/tests/fixtures/network")
    p.add_argument("--any-n", action="store_true", help="allow N != 1024 (tests only)")
    args = p.parse_args(argv)
    info = write_fixture(Path(args.model), args.data, args.sample, Path(args.out), None if args.any_n else 1024)
    print(f"wrote {args.out}: {info['bytes']} bytes, model sha256 {info['model_sha256'][:16]}...")
    return 0


if __name__ == "__main__":
    sys.exit(main())
