"""Side-by-side registration benchmark: graspd's PPF + ICP against OpenCV's ppf_match_3d
(PPF3DDetector + its ICP) and OpenCV PPF + Open3D registration_icp, on the cases exported by

    cargo run -p grasp-core --release --example registration_benchmark -- --trials N --export DIR

Each case is `<case>_scene.txt` (prepared scene rows "x y z nx ny nz"), `<kind>_model.txt` (the
model cloud, same rows), `<case>_truth.txt` (row-major 4x4 model -> scene), `<case>_ours.txt`
(our row-major pose; our PPF and ICP ms; the table normal our upright prior used).

    python compare.py DIR

prints one Markdown table: success within 2 deg / 5 mm, median rotation and translation errors,
mean time per stage, for every method, per object and overall.

Settings, matched to ours where the libraries allow (see docs/BENCHMARKS.md):
- OpenCV PPF: relativeSamplingStep = relativeDistanceStep = 0.05 (Drost's tau_d, ours too),
  match with relativeSceneSampleStep = 1/5 (every fifth scene point a reference, as ours) and
  relativeSceneDistance = 0.05. Its results are filtered by the same upright prior ours uses
  (model +z within 10 deg of the table normal): without it OpenCV returns the flipped twins.
- OpenCV ICP: ppf_match_3d_ICP(iterations=100, tolerence=0.005, rejectionScale=2.5,
  numLevels=4) on the 3 best upright PPF poses, the lowest residual kept.
- Open3D: registration_icp point-to-point from the best upright OpenCV PPF pose, two passes
  as ours (max correspondence distance 2 model sampling steps, then 8 mm), 50 iterations each,
  relative_rmse 1e-6.
"""

import glob
import os
import sys
import time

import cv2
import numpy as np
import open3d as o3d

ROT_OK_DEG = 2.0
TRANS_OK_M = 0.005
UPRIGHT_TILT_DEG = 10.0


def load_rows(path):
    return np.loadtxt(path, dtype=np.float64).reshape(-1, 6)


def pose_error(estimate, truth):
    r = estimate[:3, :3].T @ truth[:3, :3]
    angle = np.degrees(np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0)))
    return angle, np.linalg.norm(estimate[:3, 3] - truth[:3, 3])


def diameter(points):
    return np.linalg.norm(points.max(axis=0) - points.min(axis=0))


def o3d_cloud(rows):
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(rows[:, :3]))
    pc.normals = o3d.utility.Vector3dVector(rows[:, 3:])
    return pc


def upright(pose, up):
    return pose[:3, :3] @ np.array([0.0, 0.0, 1.0]) @ up >= np.cos(np.radians(UPRIGHT_TILT_DEG))


def main(directory):
    models = {}
    stats = {}
    cases = sorted(glob.glob(os.path.join(directory, "*_truth.txt")))
    if not cases:
        sys.exit(f"no *_truth.txt in {directory}")
    for truth_path in cases:
        case = os.path.basename(truth_path)[: -len("_truth.txt")]
        kind = "_".join(case.split("_")[:2])
        if kind not in models:
            rows = load_rows(os.path.join(directory, f"{kind}_model.txt"))
            detector = cv2.ppf_match_3d_PPF3DDetector(0.05, 0.05)
            t = time.perf_counter()
            detector.trainModel(rows.astype(np.float32))
            train_ms = (time.perf_counter() - t) * 1e3
            models[kind] = (rows, detector, o3d_cloud(rows), diameter(rows[:, :3]), train_ms)
        model_rows, detector, model_o3d, diam, _ = models[kind]
        truth = np.loadtxt(truth_path).reshape(4, 4)
        scene_rows = load_rows(os.path.join(directory, f"{case}_scene.txt"))
        with open(os.path.join(directory, f"{case}_ours.txt")) as f:
            lines = f.read().split("\n")
        ours_pose = np.array(lines[0].split(), dtype=float).reshape(4, 4)
        ours_ppf, ours_icp = (float(v) for v in lines[1].split())
        up = np.array(lines[2].split(), dtype=float)

        scene32 = scene_rows.astype(np.float32)
        t = time.perf_counter()
        results = detector.match(scene32, 1.0 / 5.0, 0.05)
        ppf_ms = (time.perf_counter() - t) * 1e3
        kept = [r for r in results if upright(np.asarray(r.pose), up)][:3]
        best_ppf = np.asarray(kept[0].pose) if kept else np.eye(4)

        t = time.perf_counter()
        cv_pose = best_ppf
        if kept:
            icp = cv2.ppf_match_3d_ICP(100, 0.005, 2.5, 4)
            _, refined = icp.registerModelToScene(model_rows.astype(np.float32), scene32, kept)
            cv_pose = np.asarray(min(refined, key=lambda r: r.residual).pose)
        cv_icp_ms = (time.perf_counter() - t) * 1e3

        t = time.perf_counter()
        scene_o3d = o3d_cloud(scene_rows)
        p2p = o3d.pipelines.registration.TransformationEstimationPointToPoint()
        criteria = o3d.pipelines.registration.ICPConvergenceCriteria(
            relative_fitness=1e-6, relative_rmse=1e-6, max_iteration=50
        )
        o3d_pose = best_ppf
        for gate in (2.0 * 0.05 * diam, 0.008):
            o3d_pose = o3d.pipelines.registration.registration_icp(
                model_o3d, scene_o3d, gate, o3d_pose, p2p, criteria
            ).transformation
        o3d_icp_ms = (time.perf_counter() - t) * 1e3

        for method, pose, ppf, icp_ms in (
            ("graspd PPF + ICP", ours_pose, ours_ppf, ours_icp),
            ("OpenCV PPF + OpenCV ICP", cv_pose, ppf_ms, cv_icp_ms),
            ("OpenCV PPF + Open3D ICP", np.asarray(o3d_pose), ppf_ms, o3d_icp_ms),
        ):
            rot, trans = pose_error(pose, truth)
            for key in (kind, "all"):
                s = stats.setdefault((method, key), {"n": 0, "ok": 0, "rot": [], "trans": [],
                                                     "ppf": 0.0, "icp": 0.0})
                s["n"] += 1
                s["ok"] += int(rot <= ROT_OK_DEG and trans <= TRANS_OK_M)
                s["rot"].append(rot)
                s["trans"].append(trans * 1e3)
                s["ppf"] += ppf
                s["icp"] += icp_ms
        print(f"{case}: done", file=sys.stderr)

    print("| method | object | success (≤2°, ≤5 mm) | median rot (°) | median trans (mm) "
          "| PPF (ms) | ICP (ms) | total (ms) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for (method, key), s in stats.items():
        n = s["n"]
        ppf, icp = s["ppf"] / n, s["icp"] / n
        print(f"| {method} | {key} | {s['ok']}/{n} ({100.0 * s['ok'] / n:.0f}%) "
              f"| {np.median(s['rot']):.2f} | {np.median(s['trans']):.2f} "
              f"| {ppf:.0f} | {icp:.0f} | {ppf + icp:.0f} |")
    for kind, (_, _, _, _, train_ms) in models.items():
        print(f"\nOpenCV model training, {kind}: {train_ms:.0f} ms", end="")
    print()


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "registration_cases")
