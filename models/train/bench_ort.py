"""onnxruntime latency of exported models, one thread, B = 1 (a proxy: tract is what serves;
docs/DESIGN.md §5: tract measured at ~1.5-2.5x onnxruntime for these graphs).

    /work/venv-train/bin/python models/train/bench_ort.py models/grasp_net.onnx [--n 1024] [--runs 40]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort

sys.path.insert(0, str(Path(__file__).resolve().parent))

from export import random_inputs  # noqa: E402
from model import OUTPUT_NAMES  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("models", nargs="+")
    p.add_argument("--n", type=int, default=1024)
    p.add_argument("--runs", type=int, default=40)
    args = p.parse_args(argv)
    for path in args.models:
        props = {m.key: m.value for m in onnx.load(path).metadata_props}
        so = ort.SessionOptions()
        so.intra_op_num_threads = 1
        so.inter_op_num_threads = 1
        session = ort.InferenceSession(path, so, providers=["CPUExecutionProvider"])
        k1, k2 = int(props.get("K1", 16)), int(props.get("K2", 16))
        feeds = {k: v.numpy() for k, v in random_inputs(1, args.n, k1, k2, seed=0).items()}
        for _ in range(5):
            session.run(OUTPUT_NAMES, feeds)
        times = []
        for _ in range(args.runs):
            t = time.perf_counter()
            session.run(OUTPUT_NAMES, feeds)
            times.append((time.perf_counter() - t) * 1e3)
        print(
            f"{path}: width {props.get('width')}, {props.get('params')} params, N={args.n}: "
            f"median {np.median(times):.1f} ms, p90 {np.percentile(times, 90):.1f} ms ({args.runs} runs)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
