"""Trains the grasp network on the Rust-written shards (one command, seeded, resumable).

    /work/venv-train/bin/python models/train/train.py --data /work/data/train-v1 \
        --out models/train/runs/NAME --width 1.0 [--epochs 30] [--resume]

Writes into --out: config.json (arguments, model config, split, positive weight), train.log
(a line per logged step and per epoch), epochs.jsonl (every loss term per epoch, train and
validation), last.pt (every epoch, for --resume) and best.pt (lowest validation loss).
Validation holds out whole scenes (dataset.ShardSet.split), never single samples.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))

from dataset import ShardSet, check_indices, rotate_about_camera_axis, to_batch  # noqa: E402
from losses import grasp_loss  # noqa: E402
from model import GraspNet, parameter_count  # noqa: E402


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", required=True, help="directory holding shard_*/")
    p.add_argument("--out", required=True, help="run directory (created)")
    p.add_argument("--width", type=float, default=1.0, help="channel multiplier (model.channels)")
    p.add_argument("--epochs", type=int, default=30)
    p.add_argument("--batch-size", type=int, default=8)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--weight-decay", type=float, default=1e-4)
    p.add_argument("--warmup-steps", type=int, default=200)
    p.add_argument("--clip-grad", type=float, default=5.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=1, help="torch threads (2 shared cores)")
    p.add_argument("--val-fraction", type=float, default=0.1, help="of the scenes")
    p.add_argument(
        "--pos-weight",
        default="auto",
        help="BCE weight of positive points: a number, or auto = sqrt(negatives/positives) of the "
        "training split, capped by --pos-weight-cap",
    )
    p.add_argument("--pos-weight-cap", type=float, default=10.0)
    p.add_argument("--lambda-width", type=float, default=1.0)
    p.add_argument(
        "--trans-weight",
        type=float,
        default=1.0,
        help="weight of the translation error (m) in L_pose; 1 = the contract (1 cm ~ 0.57 deg)",
    )
    p.add_argument(
        "--rot-aug-deg",
        type=float,
        default=0.0,
        help="uniform random roll about the camera axis in +-deg (0 = no augmentation; the "
        "generator's cameras never roll, so large rolls show tables the data never has)",
    )
    p.add_argument("--epoch-samples", type=int, default=0, help="samples per epoch (0 = all)")
    p.add_argument("--val-samples", type=int, default=0, help="cap on validation samples (0 = all)")
    p.add_argument("--log-every", type=int, default=50, help="steps between progress lines")
    p.add_argument("--resume", action="store_true", help="continue from --out/last.pt")
    return p.parse_args(argv)


class Log:
    def __init__(self, path: Path):
        self.f = open(path, "a", buffering=1)

    def __call__(self, msg: str) -> None:
        line = time.strftime("%Y-%m-%d %H:%M:%S ") + msg
        print(line, flush=True)
        self.f.write(line + "\n")


def lr_factor(step: int, warmup: int, total: int) -> float:
    """Linear warm-up, then cosine decay to 5% of the base rate."""
    if step < warmup:
        return (step + 1) / warmup
    t = min(1.0, (step - warmup) / max(1, total - warmup))
    return 0.05 + 0.95 * 0.5 * (1.0 + math.cos(math.pi * t))


def save_atomic(obj: dict, path: Path) -> None:
    tmp = path.with_suffix(".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def mean_terms(rows: list[tuple[dict, int]]) -> dict:
    """Averages per-batch terms: score terms by batch size, pose terms by positive points."""
    out = {}
    keys = rows[0][0].keys() if rows else []
    for key in keys:
        if key == "positives":
            out[key] = int(sum(t[key] for t, _ in rows))
            continue
        by_pos = key in ("pose", "width", "trans_m", "rot_deg", "width_mae_m")
        pairs = [(t[key], (t["positives"] if by_pos else n)) for t, n in rows]
        pairs = [(v, w) for v, w in pairs if w > 0 and not math.isnan(v)]
        wsum = sum(w for _, w in pairs)
        out[key] = sum(v * w for v, w in pairs) / wsum if wsum else float("nan")
    return out


def precision_at(score: torch.Tensor, target: torch.Tensor, k: int) -> float:
    """Fraction of each sample's k highest-scored points that are labeled positive, averaged."""
    top = score.topk(min(k, score.shape[1]), dim=1).indices
    return float(target.gather(1, top).mean())


@torch.no_grad()
def evaluate(model, data: ShardSet, items: np.ndarray, args, pos_weight: float) -> dict:
    model.eval()
    rows = []
    p10 = []
    for start in range(0, len(items), args.batch_size):
        chunk = items[start : start + args.batch_size]
        inputs, labels = to_batch(data.rows(chunk), data.meta)
        raw = model.forward_raw(**inputs)
        _, terms = grasp_loss(
            raw, inputs["xyz"], labels, pos_weight, args.lambda_width, args.trans_weight
        )
        # Unweighted BCE too: comparable across positive weights.
        terms["bce_plain"] = float(
            torch.nn.functional.binary_cross_entropy_with_logits(raw[0], labels["score"])
        )
        rows.append((terms, len(chunk)))
        p10.append((precision_at(raw[0], labels["score"], 10), len(chunk)))
    out = mean_terms(rows)
    out["point_p@10"] = sum(v * n for v, n in p10) / max(1, sum(n for _, n in p10))
    model.train()
    return out


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    log = Log(out / "train.log")
    only = None
    if args.resume:
        only = [Path(p).name for p in json.loads((out / "config.json").read_text())["shards"]]
    data = ShardSet(args.data, only=only)
    for skipped in data.skipped:
        log(f"skipped incomplete shard {skipped}")
    meta = data.meta
    train_items, val_items = data.split(args.val_fraction, args.seed)
    if args.val_samples:
        val_items = val_items[: args.val_samples]
    check_indices(data.rows(train_items[:4]), meta)
    pos_frac = data.positive_fraction(train_items)
    if args.pos_weight == "auto":
        ratio = (1 - pos_frac) / max(pos_frac, 1e-9)
        pos_weight = float(min(args.pos_weight_cap, max(1.0, math.sqrt(ratio))))
    else:
        pos_weight = float(args.pos_weight)

    torch.manual_seed(args.seed)
    model = GraspNet(args.width, k1=meta["K1"], k2=meta["K2"], r1=meta["r1"], r2=meta["r2"])
    opt = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=args.weight_decay)
    epoch_samples = args.epoch_samples or len(train_items)
    steps_per_epoch = max(1, epoch_samples // args.batch_size)
    total_steps = steps_per_epoch * args.epochs
    start_epoch, step, best = 0, 0, float("inf")
    if args.resume:
        ckpt = torch.load(out / "last.pt", weights_only=False)
        if ckpt["model_config"] != model.config:
            raise SystemExit(f"--resume: checkpoint model {ckpt['model_config']} != {model.config}")
        model.load_state_dict(ckpt["model"])
        opt.load_state_dict(ckpt["optimizer"])
        start_epoch, step, best = ckpt["epoch"] + 1, ckpt["step"], ckpt["best_val"]
        log(f"resumed from {out / 'last.pt'} after epoch {ckpt['epoch']} (step {step})")
    config = {
        "args": vars(args),
        "model_config": model.config,
        "params": parameter_count(model),
        "data_meta": meta,
        "shards": [str(s.path) for s in data.shards],
        "scene_source": data.scene_source,
        "train_samples": int(len(train_items)),
        "val_samples": int(len(val_items)),
        "train_scenes": int(len(np.unique(data.scene[train_items]))),
        "val_scenes": int(len(np.unique(data.scene[val_items]))),
        "positive_fraction": pos_frac,
        "pos_weight": pos_weight,
        "torch": torch.__version__,
    }
    (out / "config.json").write_text(json.dumps(config, indent=1))
    log(
        f"model width {args.width}: {config['params']} params; train {len(train_items)} samples / "
        f"{config['train_scenes']} scenes, val {len(val_items)} / {config['val_scenes']} "
        f"(scene key: {', '.join(data.scene_source)}); positives {pos_frac:.4f}, pos_weight {pos_weight:.3f}; "
        f"{steps_per_epoch} steps/epoch x {args.epochs} epochs, batch {args.batch_size}, threads {args.threads}"
    )

    model.train()
    for epoch in range(start_epoch, args.epochs):
        t0 = time.time()
        rng = np.random.default_rng([args.seed, epoch])  # per-epoch stream: resume-exact order
        order = rng.permutation(train_items)
        if epoch_samples > len(order):
            order = np.concatenate([order, rng.choice(train_items, epoch_samples - len(order))])
        rows = []
        for s in range(steps_per_epoch):
            chunk = order[s * args.batch_size : (s + 1) * args.batch_size]
            raw_np = data.rows(chunk)
            if args.rot_aug_deg > 0:
                angles = np.deg2rad(rng.uniform(-args.rot_aug_deg, args.rot_aug_deg, len(chunk)))
                rotate_about_camera_axis(raw_np, angles)
            inputs, labels = to_batch(raw_np, meta)
            for group in opt.param_groups:
                group["lr"] = args.lr * lr_factor(step, args.warmup_steps, total_steps)
            loss, terms = grasp_loss(
                model.forward_raw(**inputs),
                inputs["xyz"],
                labels,
                pos_weight,
                args.lambda_width,
                args.trans_weight,
            )
            if not torch.isfinite(loss):
                raise SystemExit(f"non-finite loss at epoch {epoch} step {s}: {terms}")
            opt.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), args.clip_grad)
            opt.step()
            step += 1
            rows.append((terms, len(chunk)))
            if args.log_every and (s + 1) % args.log_every == 0:
                recent = mean_terms(rows[-args.log_every :])
                log(
                    f"epoch {epoch} step {s + 1}/{steps_per_epoch} loss {recent['loss']:.4f} "
                    f"bce {recent['bce']:.4f} pose {recent['pose']:.4f} width {recent['width']:.4f} "
                    f"({(time.time() - t0) / (s + 1):.3f} s/step)"
                )
        train_time = time.time() - t0
        val = evaluate(model, data, val_items, args, pos_weight) if len(val_items) else {}
        record = {
            "epoch": epoch,
            "step": step,
            "lr": opt.param_groups[0]["lr"],
            "train": mean_terms(rows),
            "val": val,
            "train_s": train_time,
            "epoch_s": time.time() - t0,
        }
        with open(out / "epochs.jsonl", "a") as f:
            f.write(json.dumps(record) + "\n")
        tr = record["train"]
        log(
            f"epoch {epoch} done in {record['epoch_s']:.1f} s (train {train_time:.1f} s): "
            f"train loss {tr['loss']:.4f} (bce {tr['bce']:.4f} pose {tr['pose']:.4f} width {tr['width']:.4f}) | "
            + (
                f"val loss {val['loss']:.4f} bce {val['bce']:.4f} bce_plain {val['bce_plain']:.4f} "
                f"pose {val['pose']:.4f} trans {val['trans_m'] * 100:.2f} cm rot {val['rot_deg']:.1f} deg "
                f"width {val['width_mae_m'] * 1000:.1f} mm p@10 {val['point_p@10']:.3f}"
                if val
                else "no validation"
            )
        )
        val_loss = val.get("loss", tr["loss"])
        ckpt = {
            "model": model.state_dict(),
            "optimizer": opt.state_dict(),
            "model_config": model.config,
            "epoch": epoch,
            "step": step,
            "best_val": min(best, val_loss),
            "val": val,
            "data_meta": meta,
        }
        save_atomic(ckpt, out / "last.pt")
        if val_loss < best:
            best = val_loss
            save_atomic(ckpt, out / "best.pt")
            log(f"epoch {epoch}: new best validation loss {best:.4f} -> best.pt")
    return 0


if __name__ == "__main__":
    sys.exit(main())
