#!/usr/bin/env python3
"""Turns a *_joints.json of ../shared/data (a rig's joint hierarchy) into a
poseinit tree JSON: one vertex per joint (label = joint name, position =
world position), one edge per bone weighted by its length in metres.

Usage: scripts/joints_to_tree.py JOINTS.json ROOT_JOINT > tree.json
"""
import json
import math
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    source = json.load(open(sys.argv[1]))
    joints = source["joints"]
    ids = {joint["name"]: i for i, joint in enumerate(joints)}
    if sys.argv[2] not in ids:
        sys.exit(f"{sys.argv[1]}: no joint named {sys.argv[2]}")
    vertices, edges = [], []
    for i, joint in enumerate(joints):
        vertices.append({"id": i, "label": joint["name"],
                         "position": [round(x, 6) for x in joint["world_position"]]})
        parent = joint["parent"]
        if parent in ids:
            a = joints[ids[parent]]["world_position"]
            b = joint["world_position"]
            edges.append({"u": ids[parent], "v": i,
                          "weight": round(math.dist(a, b), 6)})
    tree = {"schema_version": 1, "root": ids[sys.argv[2]],
            "source": source.get("name", sys.argv[1]) + " joint hierarchy",
            "licence": source.get("licence", ""),
            "attribution": source.get("attribution", ""),
            "vertices": vertices, "edges": edges}
    json.dump(tree, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
