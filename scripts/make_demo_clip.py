#!/usr/bin/env python3
"""Authors the bundled demo clip assets/demo/demo_walk.bvh procedurally (no captured data).

A 1.73 m figure with CMU-style joint names walks forward at about 1.3 m/s, turns 90 degrees to its
left between seconds 3 and 5, and walks on; 60 fps, 8 s, centimetres, ZYX Euler channels.
Deterministic: the same script always writes the same bytes.

Usage: python3 scripts/make_demo_clip.py [OUT]   (default assets/demo/demo_walk.bvh)
"""
import math
import sys

FPS = 60
SECONDS = 8.0
CADENCE_HZ = 0.9  # gait cycles (two steps) per second
SPEED = 1.3       # m/s

# name, parent, offset (cm), is_end_site
JOINTS = [
    ("Hips", None, (0, 0, 0), False),
    ("LHipJoint", "Hips", (0, 0, 0), False),
    ("LeftUpLeg", "LHipJoint", (9, -6, 0), False),
    ("LeftLeg", "LeftUpLeg", (0, -42, 0), False),
    ("LeftFoot", "LeftLeg", (0, -41, 0), False),
    ("LeftToeBase", "LeftFoot", (0, -6, 13), False),
    ("LeftToeBase_end", "LeftToeBase", (0, 0, 6), True),
    ("RHipJoint", "Hips", (0, 0, 0), False),
    ("RightUpLeg", "RHipJoint", (-9, -6, 0), False),
    ("RightLeg", "RightUpLeg", (0, -42, 0), False),
    ("RightFoot", "RightLeg", (0, -41, 0), False),
    ("RightToeBase", "RightFoot", (0, -6, 13), False),
    ("RightToeBase_end", "RightToeBase", (0, 0, 6), True),
    ("LowerBack", "Hips", (0, 0, 0), False),
    ("Spine", "LowerBack", (0, 10, 0), False),
    ("Spine1", "Spine", (0, 12, 0), False),
    ("Neck", "Spine1", (0, 18, 0), False),
    ("Neck1", "Neck", (0, 7, 1), False),
    ("Head", "Neck1", (0, 7, 1), False),
    ("Head_end", "Head", (0, 24, 0), True),
    ("LeftShoulder", "Spine1", (2, 15, 0), False),
    ("LeftArm", "LeftShoulder", (16, 1, 0), False),
    ("LeftForeArm", "LeftArm", (28, 0, 0), False),
    ("LeftHand", "LeftForeArm", (25, 0, 0), False),
    ("LeftHandIndex1", "LeftHand", (8, 0, 0), False),
    ("LeftHandIndex1_end", "LeftHandIndex1", (6, 0, 0), True),
    ("LThumb", "LeftHand", (2, 0, 3), False),
    ("LThumb_end", "LThumb", (3, 0, 2), True),
    ("RightShoulder", "Spine1", (-2, 15, 0), False),
    ("RightArm", "RightShoulder", (-16, 1, 0), False),
    ("RightForeArm", "RightArm", (-28, 0, 0), False),
    ("RightHand", "RightForeArm", (-25, 0, 0), False),
    ("RightHandIndex1", "RightHand", (-8, 0, 0), False),
    ("RightHandIndex1_end", "RightHandIndex1", (-6, 0, 0), True),
    ("RThumb", "RightHand", (-2, 0, 3), False),
    ("RThumb_end", "RThumb", (-3, 0, 2), True),
]
HIP_HEIGHT_CM = 95.0


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def zyx_degrees(r):
    """Angles (z, y, x) in degrees with r = Rz(z) Ry(y) Rx(x)."""
    y = math.asin(max(-1.0, min(1.0, -r[2][0])))
    z = math.atan2(r[1][0], r[0][0])
    x = math.atan2(r[2][1], r[2][2])
    return tuple(math.degrees(v) for v in (z, y, x))


def smoothstep(t):
    t = max(0.0, min(1.0, t))
    return t * t * (3 - 2 * t)


def pose(t, state):
    """Local rotation matrices per joint name and the root position (cm) at time t (s)."""
    d = math.radians
    # Heading: a 90-degree left turn (about +Y) eased in between 3 s and 5 s.
    yaw = d(90) * smoothstep((t - 3.0) / 2.0)
    phase = 2 * math.pi * CADENCE_HZ * t
    rot = {}
    # Legs: hip flexion is a negative X rotation (the leg swings towards +Z, the walking direction).
    for side, offset in (("Left", 0.0), ("Right", math.pi)):
        p = phase + offset
        hip = -d(8) - d(22) * math.sin(p)
        knee = d(8) + d(30) * max(0.0, math.sin(p + 0.6)) ** 1.5
        ankle = d(4) * math.sin(p - 0.9)
        rot[side + "UpLeg"] = rx(hip)
        rot[side + "Leg"] = rx(knee)
        rot[side + "Foot"] = rx(ankle)
        rot[side + "ToeBase"] = rx(-d(10) * max(0.0, -math.sin(p)))
    # Arms hang about 75 degrees below the T-pose and swing against the legs.
    swing = d(18) * math.sin(phase)
    rot["LeftArm"] = mul(rx(swing), rz(-d(75)))
    rot["RightArm"] = mul(rx(-swing), rz(d(75)))
    rot["LeftForeArm"] = ry(-d(15) - d(10) * max(0.0, math.sin(phase)))
    rot["RightForeArm"] = ry(d(15) + d(10) * max(0.0, -math.sin(phase)))
    rot["LeftHandIndex1"] = rz(-d(20))
    rot["RightHandIndex1"] = rz(d(20))
    rot["LThumb"] = ry(-d(20))
    rot["RThumb"] = ry(d(20))
    # Torso: counter-rotation to the pelvis, head steady and looking into the turn.
    rot["Hips"] = mul(ry(yaw + d(5) * math.sin(phase)), rx(d(3)))
    rot["Spine"] = ry(-d(4) * math.sin(phase))
    rot["Spine1"] = ry(-d(3) * math.sin(phase))
    turning = math.exp(-((t - 4.0) ** 2) / 0.8)
    rot["Neck1"] = ry(d(12) * turning)
    rot["Head"] = rx(d(4))
    # Root: integrate the heading for the path; the pelvis bobs twice per cycle.
    dt = 1.0 / FPS
    if state["t"] is not None:
        step = SPEED * 100 * (t - state["t"])
        state["x"] += step * math.sin(yaw)
        state["z"] += step * math.cos(yaw)
    state["t"] = t
    bob = 1.8 * math.cos(2 * phase)
    sway = 1.5 * math.sin(phase)
    root = (state["x"] + sway * math.cos(yaw), HIP_HEIGHT_CM - 2.0 + bob, state["z"] - sway * math.sin(yaw))
    del dt
    return rot, root


def fmt(v):
    s = "%.4f" % v
    return "0" if s in ("0.0000", "-0.0000") else s


def write(path):
    children = {}
    for name, parent, _, _ in JOINTS:
        children.setdefault(parent, []).append(name)
    info = {name: (parent, off, end) for name, parent, off, end in JOINTS}
    out = ["HIERARCHY"]
    order = []

    def emit(name, depth):
        parent, off, end = info[name]
        ind = "\t" * depth
        if end:
            out.append(ind + "End Site")
        else:
            out.append(ind + ("ROOT " if parent is None else "JOINT ") + name)
            order.append(name)
        out.append(ind + "{")
        out.append(ind + "\tOFFSET %s %s %s" % tuple(fmt(v) for v in off))
        if not end:
            if parent is None:
                out.append(ind + "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation")
            else:
                out.append(ind + "\tCHANNELS 3 Zrotation Yrotation Xrotation")
        for c in children.get(name, []):
            emit(c, depth + 1)
        out.append(ind + "}")

    emit("Hips", 0)
    frames = int(round(SECONDS * FPS)) + 1
    out.append("MOTION")
    out.append("Frames: %d" % frames)
    out.append("Frame Time: %.8f" % (1.0 / FPS))
    state = {"t": None, "x": 0.0, "z": 0.0}
    identity = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    for f in range(frames):
        rot, root = pose(f / FPS, state)
        values = list(root)
        for name in order:
            values.extend(zyx_degrees(rot.get(name, identity)))
        out.append(" ".join(fmt(v) for v in values))
    with open(path, "w", newline="\n") as fh:
        fh.write("\n".join(out) + "\n")


if __name__ == "__main__":
    write(sys.argv[1] if len(sys.argv) > 1 else "assets/demo/demo_walk.bvh")
