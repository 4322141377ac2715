"""Plans grasps for a cloud file with graspd's REST API (POST /plan) and prints them.

    python rest_client.py --url http://127.0.0.1:8080 --cloud examples/scene.ply
    python rest_client.py --cloud examples/functional/drawer_pull.ply --task drawer_pull
    python rest_client.py --demo-error

Exit status: 0 when the server planned (an empty list of grasps included: "no feasible grasp" is
an answer), 1 when it refused the request (its error body is printed), 2 for a bad option, 3
when it cannot be reached. --demo-error asks for 0 grasps, which the server refuses naming the
field `max_grasps`, so it exits 1.
"""

import argparse
import base64
import pathlib
import sys

import requests

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXIT_REFUSED = 1
EXIT_UNREACHABLE = 3


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--url", default="http://127.0.0.1:8080", help="graspd's REST URL")
    parser.add_argument(
        "--cloud",
        type=pathlib.Path,
        default=ROOT / "examples" / "scene.ply",
        help="a PLY file of the scene, in the camera frame (meters)",
    )
    parser.add_argument(
        "--task",
        default="pick",
        help="pick, door_handle, drawer_pull, kettle_handle (the functional tasks register "
        "their object model in the scene and report its task frame)",
    )
    parser.add_argument("--max-grasps", type=int, default=5)
    parser.add_argument("--seed", type=int, default=42)
    parser.add_argument(
        "--demo-error",
        action="store_true",
        help="ask for 0 grasps to show how a refusal reads",
    )
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds")
    return parser.parse_args()


def plan_request(args):
    ply = args.cloud.read_bytes()
    return {
        "cloud": {"ply_b64": base64.b64encode(ply).decode("ascii")},
        "task": {"kind": args.task},
        # The server takes 1 to 100.
        "max_grasps": 0 if args.demo_error else args.max_grasps,
        "seed": args.seed,
    }


def vector(values, digits=3):
    return "[" + ", ".join(f"{v:.{digits}f}" for v in values) + "]"


def print_plan(response):
    grasps = response["grasps"]
    print(
        f"{len(grasps)} grasps from {response['candidates']} candidates, "
        f"{response['cloud']['points_used']} points used, planner {response['model']['name']}"
    )
    for i, g in enumerate(grasps):
        # joints and energy_j are null when no robot check ran.
        joints = vector(g["joints"]) if g["joints"] is not None else "-"
        energy = f"{g['energy_j']:.2f} J" if g["energy_j"] is not None else "-"
        print(
            f"  #{i} score {g['score']:.3f}  width {g['width']:.4f} m  "
            f"position {vector(g['position'])} m  orientation_wxyz "
            f"{vector(g['orientation_wxyz'])}  joints {joints} rad  energy {energy}"
        )
    rejected = {reason: n for reason, n in response["rejected"].items() if n > 0}
    print("rejected: " + (", ".join(f"{r} {n}" for r, n in rejected.items()) or "none"))
    frame = response.get("task_frame")
    if frame is not None:
        axis = vector(frame["rotation_axis"]) if frame["rotation_axis"] is not None else "none"
        print(
            f"task frame ({frame['source']}): origin {vector(frame['origin'])} m, "
            f"force direction {vector(frame['force_direction'])}, rotation axis {axis}"
        )
    elif response.get("no_task_frame_reason"):
        print(f"no task frame: {response['no_task_frame_reason']}")
    total_ms = sum(response["timings_ms"].values())
    print(f"server time {total_ms:.1f} ms")


def print_refusal(response):
    """Every graspd error has the body {"error": {"code", "message", "field"?}}."""
    try:
        error = response.json()["error"]
    except (ValueError, KeyError, TypeError):
        print(f"graspd answered {response.status_code}: {response.text}", file=sys.stderr)
        return
    field = f", field {error['field']}" if error.get("field") else ""
    print(
        f"refused: HTTP {response.status_code} {error['code']}{field}: {error['message']}",
        file=sys.stderr,
    )


def main():
    args = parse_args()
    url = args.url.rstrip("/") + "/plan"
    try:
        response = requests.post(url, json=plan_request(args), timeout=args.timeout)
    except requests.ConnectionError as e:
        print(f"cannot reach graspd at {url}: {e}", file=sys.stderr)
        return EXIT_UNREACHABLE
    if not response.ok:
        print_refusal(response)
        return EXIT_REFUSED
    print_plan(response.json())
    return 0


if __name__ == "__main__":
    sys.exit(main())
