"""Checks that every grpcurl request body of a Markdown file is a valid grasp.v1 message.

    python check_grpcurl_examples.py --stubs clients/python/gen README.md

grpcurl is not needed: each `grpcurl ... -d '<json>' ... grasp.v1.GraspPlanner/<Method>` is
parsed with the protobuf JSON mapping (what grpcurl itself applies) into the method's request
message, so a misspelt field or enum name fails here. A body given as the format of a printf
piped into `grpcurl -d @` is checked with an empty string for its `%s`. Exit status: 0 when all
parse (and at least one was found), 1 otherwise.
"""

import argparse
import pathlib
import re
import sys

from google.protobuf import json_format

HERE = pathlib.Path(__file__).resolve().parent
# The body is grpcurl's -d argument, or the format of a printf piped into `grpcurl -d @` (how a
# file's base64 is spliced in: one argument cannot hold it), its `%s` standing for a string.
EXAMPLE = re.compile(
    r"(?:grpcurl\b[^\n]*?-d|printf) '(?P<body>[^']*)'(?:[^\n]|\\\n)*?"
    r"grasp\.v1\.GraspPlanner/(?P<rpc>\w+)"
)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stubs", type=pathlib.Path, default=HERE / "gen")
    parser.add_argument("markdown", type=pathlib.Path)
    args = parser.parse_args()
    sys.path.insert(0, str(args.stubs))
    from grasp.v1 import grasp_pb2

    service = grasp_pb2.DESCRIPTOR.services_by_name["GraspPlanner"]
    examples = list(EXAMPLE.finditer(args.markdown.read_text()))
    failed = 0
    for example in examples:
        rpc = example["rpc"]
        method = service.methods_by_name.get(rpc)
        if method is None:
            print(f"{args.markdown}: GraspPlanner has no rpc {rpc}", file=sys.stderr)
            failed += 1
            continue
        message = getattr(grasp_pb2, method.input_type.name)()
        try:
            json_format.Parse(example["body"].replace("%s", ""), message)
        except json_format.ParseError as e:
            print(f"{args.markdown}: the {rpc} body is not a {method.input_type.name}: {e}",
                  file=sys.stderr)
            failed += 1
            continue
        print(f"{rpc}: a valid {method.input_type.name} ({message.ByteSize()} bytes)")
    if not examples:
        print(f"{args.markdown}: no grpcurl -d example found", file=sys.stderr)
        return 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
