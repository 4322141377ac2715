"""Plans grasps for a cloud file with graspd's gRPC API (grasp.v1.GraspPlanner/Plan).

    clients/python/generate.sh                 # the stubs, once, into clients/python/gen
    python grpc_client.py --target 127.0.0.1:50051 --cloud examples/scene.ply
    python grpc_client.py --request-json examples/grpc_plan_request.json
    python grpc_client.py --demo-error

--request-json takes a whole PlanRequest in the protobuf JSON mapping (lowerCamelCase names,
enums by name), the body grpcurl's -d takes. Exit status: 0 when the server planned (no grasp
included), 1 when it refused the call (status code, message and google.rpc details printed), 2
for a bad option or missing stubs, 3 when it cannot be reached. --demo-error sends
task.kind = 99, which no TaskKind has, so it exits 1 with INVALID_ARGUMENT naming `task.kind`.
"""

import argparse
import pathlib
import sys

import grpc
from google.protobuf import json_format
from google.rpc import error_details_pb2
from grpc_status import rpc_status

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
EXIT_REFUSED = 1
# argparse's own.
EXIT_USAGE = 2
EXIT_UNREACHABLE = 3


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", default="127.0.0.1:50051", help="graspd's gRPC host:port")
    parser.add_argument(
        "--stubs",
        type=pathlib.Path,
        default=HERE / "gen",
        help="where generate.sh wrote grasp/v1/grasp_pb2*.py",
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument(
        "--cloud",
        type=pathlib.Path,
        default=ROOT / "examples" / "scene.ply",
        help="a PLY file of the scene, in the camera frame (meters)",
    )
    source.add_argument(
        "--request-json",
        type=pathlib.Path,
        help="a whole PlanRequest as protobuf JSON (the --cloud and task options are unused)",
    )
    parser.add_argument(
        "--task",
        default="pick",
        help="pick, door_handle, drawer_pull, kettle_handle: a TaskKind without its prefix",
    )
    parser.add_argument("--max-grasps", type=int, default=5)
    parser.add_argument("--seed", type=int, default=42)
    parser.add_argument(
        "--demo-error",
        action="store_true",
        help="send task.kind = 99 to show how a refusal and its details read",
    )
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds")
    return parser.parse_args()


def load_stubs(directory):
    if not (directory / "grasp" / "v1" / "grasp_pb2.py").exists():
        print(f"no stubs in {directory}: run clients/python/generate.sh", file=sys.stderr)
        sys.exit(EXIT_USAGE)
    # The generated modules import each other as `grasp.v1.*`.
    sys.path.insert(0, str(directory))
    from grasp.v1 import grasp_pb2, grasp_pb2_grpc

    return grasp_pb2, grasp_pb2_grpc


def task_kind(pb, name):
    try:
        return pb.TaskKind.Value("TASK_KIND_" + name.upper())
    except ValueError:
        kinds = [k[len("TASK_KIND_"):].lower() for k in pb.TaskKind.keys()[1:]]
        print(f"unknown task {name}; expected one of: {', '.join(kinds)}", file=sys.stderr)
        sys.exit(EXIT_USAGE)


def plan_request(pb, args):
    if args.request_json is not None:
        request = json_format.Parse(args.request_json.read_text(), pb.PlanRequest())
    else:
        request = pb.PlanRequest(
            cloud=pb.Cloud(ply=args.cloud.read_bytes()),
            task=pb.Task(kind=task_kind(pb, args.task)),
            max_grasps=args.max_grasps,
            seed=args.seed,
        )
    if args.demo_error:
        # proto3 enums are open: any int goes on the wire, and the server must refuse it.
        request.task.kind = 99
    return request


def vector(values, digits=3):
    return "[" + ", ".join(f"{v:.{digits}f}" for v in values) + "]"


def xyz(p):
    return vector((p.x, p.y, p.z))


def print_plan(pb, response):
    print(
        f"{len(response.grasps)} grasps from {response.candidates} candidates, "
        f"{response.cloud.points_used} points used, planner {response.model.name}"
    )
    for i, g in enumerate(response.grasps):
        # A Pose is geometry_msgs': position (m) and a unit quaternion in x, y, z, w order.
        q = g.pose.orientation
        # Repeated and scalar fields have no null: empty joints and a 0 energy mean that no
        # robot check ran.
        joints = vector(g.joints_rad) if g.joints_rad else "-"
        energy = f"{g.energy_j:.2f} J" if g.joints_rad else "-"
        print(
            f"  #{i} score {g.score:.3f}  width {g.width_m:.4f} m  "
            f"position {xyz(g.pose.position)} m  orientation_xyzw "
            f"{vector((q.x, q.y, q.z, q.w))}  joints {joints} rad  energy {energy}"
        )
    rejected = [r for r in response.rejected if r.count > 0]
    names = [f"{pb.RejectReason.Name(r.reason)} {r.count}" for r in rejected]
    print("rejected: " + (", ".join(names) or "none"))
    if response.HasField("task_frame"):
        frame = response.task_frame.frame
        axis = xyz(frame.rotation_axis) if frame.HasField("rotation_axis") else "none"
        source = pb.TaskFrameSource.Name(response.task_frame.source)
        print(
            f"task frame ({source}): origin {xyz(frame.origin)} m, "
            f"force direction {xyz(frame.force_direction)}, rotation axis {axis}"
        )
    elif response.no_task_frame_reason:
        print(f"no task frame: {response.no_task_frame_reason}")
    total_ms = sum(t.duration_ms for t in response.timings)
    print(f"server time {total_ms:.1f} ms")


def print_refusal(call):
    """The status, then the google.rpc details graspd attaches (grpc-status-details-bin)."""
    print(f"refused: {call.code().name}: {call.details()}", file=sys.stderr)
    status = rpc_status.from_call(call)
    if status is None:
        return
    for detail in status.details:
        if detail.Is(error_details_pb2.ErrorInfo.DESCRIPTOR):
            info = error_details_pb2.ErrorInfo()
            detail.Unpack(info)
            print(f"  ErrorInfo reason {info.reason}, domain {info.domain}", file=sys.stderr)
        elif detail.Is(error_details_pb2.BadRequest.DESCRIPTOR):
            bad = error_details_pb2.BadRequest()
            detail.Unpack(bad)
            for v in bad.field_violations:
                print(f"  BadRequest field {v.field}: {v.description}", file=sys.stderr)
        elif detail.Is(error_details_pb2.RetryInfo.DESCRIPTOR):
            retry = error_details_pb2.RetryInfo()
            detail.Unpack(retry)
            print(f"  RetryInfo retry after {retry.retry_delay.ToTimedelta()}", file=sys.stderr)
        else:
            print(f"  {detail.type_url}", file=sys.stderr)


def main():
    args = parse_args()
    pb, pb_grpc = load_stubs(args.stubs)
    request = plan_request(pb, args)
    with grpc.insecure_channel(args.target) as channel:
        try:
            grpc.channel_ready_future(channel).result(timeout=10)
        except grpc.FutureTimeoutError:
            print(f"cannot reach graspd at {args.target}", file=sys.stderr)
            return EXIT_UNREACHABLE
        try:
            response = pb_grpc.GraspPlannerStub(channel).Plan(request, timeout=args.timeout)
        except grpc.RpcError as call:
            print_refusal(call)
            return EXIT_REFUSED
    print_plan(pb, response)
    return 0


if __name__ == "__main__":
    sys.exit(main())
