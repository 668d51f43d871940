#!/usr/bin/env python3
"""Write the seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/).

link_frame: frames built here. The file-parser targets: small valid files taken from calib/,
scenes/ and tests/data (shortened where the original is large), plus edge cases; targets that
dispatch on the first input byte get that byte prefixed.


Frames follow include/skinaid/hw/link_protocol.hpp: 0x00, COBS(raw), 0x00 with raw =
version, type, board id, flags, seq u16 LE, board time u32 LE [us], body, CRC-16/CCITT-FALSE
big-endian. Run: /usr/bin/python3 tests/fuzz/make_corpus.py (deterministic; overwrites)."""
import json
import os
import struct

CORPUS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")
HERE = os.path.join(CORPUS, "link_frame")
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def crc16(data, crc=0xFFFF):
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def cobs(data):
    out, block = bytearray(), bytearray()
    for b in data:
        if b == 0:
            out += bytes([len(block) + 1]) + block
            block = bytearray()
        else:
            block.append(b)
            if len(block) == 254:
                out += b"\xff" + block
                block = bytearray()
    return bytes(out + bytes([len(block) + 1]) + block)


def raw(type_, board, seq, t, body, flags=0, version=1):
    r = bytes([version, type_, board, flags]) + struct.pack("<HI", seq, t) + body
    return r + struct.pack(">H", crc16(r))


def frame(r):
    return b"\x00" + cobs(r) + b"\x00"


def samples(n, start=0):
    body = bytes([n])
    for i in range(n):
        body += bytes([i, 1 if i % 2 == 0 else 2]) + struct.pack("<H", (start + 97 * i) % 65536)
        body += bytes([0 if i % 5 else 0x02])
    return body


HEARTBEAT = bytes([0, 3]) + struct.pack("<H", 100) + bytes([16, 0]) + struct.pack("<5H", 1, 2, 3, 4, 500)
CONFIG = bytes([7]) + struct.pack("<HH", 250, 1000) + bytes([3, 0, 1, 0x5A, 1, 1, 0x5B, 2, 2, 0])

seeds = {
    "samples_16": frame(raw(1, 1, 0, 10000, samples(16), flags=1)),
    "samples_32_max": frame(raw(1, 2, 65535, 0xFFFFFFF0, samples(32, 5))),
    "samples_empty": frame(raw(1, 3, 7, 1, samples(0))),
    "heartbeat": frame(raw(2, 1, 1, 20000, HEARTBEAT)),
    "config": frame(raw(3, 255, 0, 0, CONFIG)),
    "two_frames": frame(raw(1, 1, 1, 10000, samples(4))) + frame(raw(1, 1, 2, 20000, samples(4))),
    "bad_crc": frame(raw(1, 1, 3, 30000, samples(8))[:-1] + b"\x00"),
    "bad_version": frame(raw(1, 1, 4, 40000, samples(2), version=2)),
    "bad_type": frame(raw(9, 1, 5, 50000, samples(2))),
    "count_too_big": frame(raw(1, 1, 6, 60000, bytes([40]) + bytes(20))),
    "truncated": frame(raw(1, 1, 7, 70000, samples(8)))[:30],
    "garbage_then_frame": bytes(range(1, 200)) + frame(raw(2, 4, 9, 90000, HEARTBEAT)),
    "restart_sequence": frame(raw(1, 5, 900, 9000000, samples(2)))
    + frame(raw(2, 5, 0, 100, HEARTBEAT, flags=1))
    + frame(raw(1, 5, 1, 10100, samples(2))),
}

os.makedirs(HERE, exist_ok=True)
for name, data in seeds.items():
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)
print(f"wrote {len(seeds)} seeds to {HERE}")


# ---- file-parser targets ----------------------------------------------------------------------


def repo(rel):
    with open(os.path.join(ROOT, rel), "rb") as f:
        return f.read()


def write_corpus(target, files):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    # Seeds this script does not write (reproducers of fixed crashes, crash-*, and edge cases
    # written by hand, *-edge-*) are kept; everything else is rewritten from calib/.
    for old in os.listdir(d):
        if not old.startswith("crash-") and "-edge-" not in old or old in files:
            os.remove(os.path.join(d, old))
    for name, data in files.items():
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)
    print(f"wrote {len(files)} seeds to {d}")


def short_layout(rel, keep_rows=3):
    """A layout cut to its header and the first `keep_rows` rows of each list (still valid)."""
    out, rows = [], 0
    for line in repo(rel).decode().splitlines(keepends=True):
        if line.startswith("      - "):
            rows += 1
            if rows > keep_rows:
                continue
        else:
            rows = 0
        out.append(line)
    return "".join(out).encode()


YAML_EDGE = {
    "empty": b"",
    "not_a_map": b"- 1\n- 2\n",
    "unclosed": b"{a: [1, 2\n",
    "deep": b"[" * 200 + b"]" * 200,
    "anchors": b"a: &x {b: *x}\n",
    "tab": b"a:\t1\n\tb: 2\n",
}

# fuzz_yaml_config: first byte = loader index (tests/fuzz/fuzz_yaml_config.cpp, enum Loader).
YAML_LOADERS = [
    ("aid", ["calib/aid/paper-exp1.yaml", "calib/aid/paper-exp2.yaml", "calib/aid/fused-exp1.yaml"]),
    ("robot", ["calib/robots/asibot5.yaml", "calib/robots/viper850.yaml", "calib/robots/amor6.yaml"]),
    ("robot_station", ["calib/stations/robot-sim.yaml", "calib/stations/robot-boards.yaml",
                       "calib/stations/robot-viper850-si1143.yaml", "calib/stations/robot-kinect.yaml",
                       "calib/stations/robot-sim-depth.yaml"]),
    ("operator_station", ["calib/stations/operator.yaml", "calib/stations/operator-two-machines.yaml"]),
    ("command_validity", ["calib/stations/operator.yaml", "calib/stations/robot-sim.yaml"]),
    ("hw_exp2", ["calib/hw/asibot5-exp2-boards.yaml"]),
    ("hw_viper", ["calib/hw/viper850-si1143.yaml"]),
    ("response", ["calib/sensors/gp2d120.yaml", "calib/sensors/si1143.yaml",
                  "calib/sensors/tcnd5000.yaml", "calib/sensors/depth.yaml"]),
    ("spec", ["calib/skins/viper850.spec.yaml", "calib/skins/asibot5-exp2.spec.yaml"]),
    ("camera", ["calib/cameras/kinect-v1.yaml", "calib/cameras/pmd-nano.yaml"]),
    ("population", ["calib/operators/population.yaml"]),
    ("hybrid", ["calib/stations/operator.yaml"]),
    ("experiment", ["calib/experiments/exp1.yaml", "calib/experiments/exp2.yaml",
                    "calib/experiments/exp1-servo.yaml"]),
]
files = {}
for index, (name, paths) in enumerate(YAML_LOADERS):
    for p in paths:
        files[f"{name}-{os.path.basename(p)}"] = bytes([index]) + repo(p)
    for edge, data in YAML_EDGE.items():
        files[f"{name}-edge-{edge}"] = bytes([index]) + data
write_corpus("yaml_config", files)

write_corpus("urdf", {
    "asibot5.urdf": repo("calib/robots/asibot5.urdf"),
    "viper850.urdf": repo("calib/robots/viper850.urdf"),
    "amor6.urdf": repo("calib/robots/amor6.urdf"),
    "empty": b"",
    "no_robot": b"<?xml version='1.0'?><link name='a'/>",
    "loop": b"<robot name='r'><link name='a'/><link name='b'/>"
            b"<joint name='j1' type='fixed'><parent link='a'/><child link='b'/></joint>"
            b"<joint name='j2' type='fixed'><parent link='b'/><child link='a'/></joint></robot>",
    "branch": b"<robot name='r'><link name='a'/><link name='b'/><link name='c'/>"
              b"<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
              b"<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
              b"<joint name='j2' type='continuous'><parent link='a'/><child link='c'/></joint></robot>",
})

write_corpus("scene", {
    "fridge.yaml": repo("scenes/fridge/scene.yaml"),
    "table.yaml": repo("scenes/table/scene.yaml"),
    **{f"edge-{k}": v for k, v in YAML_EDGE.items()},
})

write_corpus("skin_layout", {
    "viper850-short.yaml": short_layout("calib/skins/viper850.yaml"),
    "asibot5-exp1-short.yaml": short_layout("calib/skins/asibot5-exp1.yaml"),
    "asibot5-exp2-short.yaml": short_layout("calib/skins/asibot5-exp2.yaml", 2),
    **{f"edge-{k}": v for k, v in YAML_EDGE.items()},
})

WEIGHTS = b"""format: skinaid-weights
version: 1
scenario: "fridge"
layout: "asibot5-exp1"
layout_hash: "0123456789abcdef"
robot: "asibot5"
date: "2026-12-20"
produced_by: "fuzz seed"
learning: {gamma: 0.5, eta: 0.1, epsilon: 0.001, reference_dt: 0.02}
links:
  - link: "link1"
    virtual: ["link1_t0", "link1_t1"]
    proximity: ["link1_p0", "link1_p1", "link1_p2"]
    weights:
      - [0, 0, 0.25]
      - [1, 2, 1.5]
  - link: "link2"
    virtual: []
    proximity: ["link2_p0"]
    weights: []
"""
write_corpus("weight_set", {
    "fridge.weights.yaml": WEIGHTS,
    "out_of_range": WEIGHTS.replace(b"[1, 2, 1.5]", b"[7, 2, 1.5]"),
    "negative": WEIGHTS.replace(b"[0, 0, 0.25]", b"[0, 0, -1]"),
    "map_ids": WEIGHTS.replace(b'["link1_t0", "link1_t1"]', b"[{a: 1}, [2]]"),
    **{f"edge-{k}": v for k, v in YAML_EDGE.items()},
})

PCD_HEAD = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
PCD_ASCII = (PCD_HEAD + "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
             "0 0 0\n0.1 0.2 0.3\nnan nan nan\n").encode()
PCD_BIN = (PCD_HEAD + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n").encode() + struct.pack("<6f", 0, 0, 0, 1, 2, 3)
PCD_ORG = (PCD_HEAD.replace("x y z", "x y z").replace("SIZE 4 4 4", "SIZE 4 4 4") +
           "WIDTH 2\nHEIGHT 2\nPOINTS 4\nDATA ascii\n0 0 0\n1 1 1\n2 2 2\n3 3 3\n").encode()
PCD_RGB = ("VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 1\n"
           "HEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3 4278190335\n").encode()
PCD_OVERFLOW = (PCD_HEAD + "WIDTH 4294967296\nHEIGHT 4294967296\nPOINTS 0\nDATA ascii\n").encode()
PLY_ASCII = (b"ply\nformat ascii 1.0\ncomment seed\nelement vertex 3\nproperty float x\n"
             b"property float y\nproperty float z\nelement face 1\n"
             b"property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
PLY_BIN = (b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
           b"property float y\nproperty float z\nproperty uchar red\nend_header\n"
           + struct.pack("<3fB3fB", 0, 0, 0, 255, 1, 2, 3, 7))
PLY_BE = PLY_BIN.replace(b"little", b"big")
write_corpus("cloud", {
    "ascii.pcd": b"\x00" + PCD_ASCII,
    "binary.pcd": b"\x00" + PCD_BIN,
    "organised.pcd": b"\x00" + PCD_ORG,
    "rgb.pcd": b"\x00" + PCD_RGB,
    "overflow.pcd": b"\x00" + PCD_OVERFLOW,
    "cabbage-head.pcd": b"\x00" + repo("scenes/fridge/cabbage.pcd")[:2048],
    "ascii.ply": b"\x01" + PLY_ASCII,
    "binary.ply": b"\x01" + PLY_BIN,
    "big_endian.ply": b"\x01" + PLY_BE,
    "fruit_bowl-head.ply": b"\x01" + repo("scenes/table/fruit_bowl.ply")[:2048],
    "empty.pcd": b"\x00",
    "empty.ply": b"\x01",
})

write_corpus("run_log", {
    "rmax-profile.csv": repo("tests/data/rmax-profile.csv"),
    "operator-script.csv": repo("calib/stations/operator-script.csv"),
    "meta.csv": b"# robot: asibot5\n# date: today\nt [s],q1 [rad],taxel:link1_t0 [N]\n"
                b"0,1.5,-0.25\n0.02,nan,inf\n# comment\n\n0.04,-inf,1e308\n",
    "bom_crlf.csv": b"\xEF\xBB\xBF# robot: a\r\n t [s] , q1 [ rad ] \r\n0,1\r\n",
    "bad.csv": b"t [s],q1 rad,q1 [rad]\n0,x\n1,2,3\n",
    "empty": b"",
})

write_corpus("input_script", {
    "operator-script.csv": repo("calib/stations/operator-script.csv"),
    "minimal.csv": b"t [s],dx [m],dy [m],dz [m],pitch [rad],yaw [rad],buttons [1],enable [1],fresh [1]\n"
                   b"0,0,0,0,0,0,0,1,1\n0.5,nan,inf,-inf,1,2,4294967295,0,0\n",
    "not_increasing.csv": b"t [s],dx [m],dy [m],dz [m],pitch [rad],yaw [rad],buttons [1],enable [1],fresh [1]\n"
                          b"1,0,0,0,0,0,0,1,1\n1,0,0,0,0,0,0,1,1\n",
    "empty": b"",
})

write_corpus("visp_camera", {
    "hand-rgb.xml": b"\x00" + repo("calib/cameras/hand-rgb.xml"),
    "hand-rgb-distorted.xml": b"\x04" + repo("calib/cameras/hand-rgb-distorted.xml"),
    "static-rgb.xml": b"\x02" + repo("calib/cameras/hand-rgb.xml"),
    "empty": b"\x00",
    "not_xml": b"\x00<root><camera><name>hand_rgb</name>",
})


def ev(type_, code, value, sec=1, usec=0):
    return struct.pack("<qqHHi", sec, usec, type_, code, value)


EV_SYN, EV_KEY, EV_ABS = 0, 1, 3
SYN_REPORT, SYN_DROPPED = 0, 3
ABS_X, ABS_Y, ABS_RX, ABS_RY = 0, 1, 3, 4
BTN_SOUTH, BTN_TL = 0x130, 0x136
frame1 = ev(EV_KEY, BTN_TL, 1) + ev(EV_ABS, ABS_Y, -32768) + ev(EV_ABS, ABS_X, 20000) + ev(EV_SYN, SYN_REPORT, 0)
frame2 = ev(EV_ABS, ABS_RY, 32767) + ev(EV_ABS, ABS_RX, 100) + ev(EV_KEY, BTN_SOUTH, 1) + ev(EV_SYN, SYN_REPORT, 0)
write_corpus("evdev", {
    "frames": b"\x00" + frame1 + frame2,
    "frames_narrow": b"\x01" + ev(EV_ABS, ABS_X, 4) + ev(EV_ABS, ABS_Y, -3) + ev(EV_SYN, SYN_REPORT, 0),
    "dropped": b"\x00" + frame1 + ev(EV_SYN, SYN_DROPPED, 0) + frame2 + ev(EV_SYN, SYN_REPORT, 0),
    "truncated": b"\x00" + frame1 + frame2[:30],
    "empty": b"\x00",
})

# fuzz_partial: partial.json of a sharded experiment run (sim/experiment_shard.cpp).
TRIAL = {"assist_pct": 0.0, "assisted_pct": 0.0, "collided": "", "collision_force_n": 0.0,
         "collisions": 0, "completed": True, "condition": "none", "learning": False,
         "log_file": "", "operator": 1, "operator_speed": 0.166, "trust": 0.5, "risk": 1.0, "order": 1, "penalty_s": 0.0,
         "phase": "measure", "r_max_p90": 0.279, "repetition": 1, "score_s": 10.51,
         "seed": 9561679538993678924, "session": 1, "submovements": 4, "task": 1,
         "time_s": 10.51, "trial": 1, "w_max": [0.0] * 5, "w_mean": [0.0] * 5}
PARTIAL = {"config": "calib/experiments/exp1.yaml", "experiment": "exp1",
           "fingerprint": "3bef199bd3eaa954", "format": "skinaid experiment partial", "jobs": 1,
           "links": ["link1", "link2", "link3", "link4", "link5"],
           "overrides": {"conditions": ["none"], "log_operator": 0, "operators": 1,
                         "population_scale": [], "seed": 7},
           "shard": {"count": 1, "index": 1}, "trials": [TRIAL], "version": 2, "wall_s": 0.5}
nan_trial = dict(TRIAL, r_max_p90="nan", time_s="inf")
scaled = dict(PARTIAL, overrides=dict(PARTIAL["overrides"],
                                      population_scale=[{"parameter": "speed", "factor": 0.5}]))
write_corpus("partial", {
    "one_shard.json": json.dumps(PARTIAL, indent=1).encode(),
    "non_finite.json": json.dumps(dict(PARTIAL, trials=[nan_trial])).encode(),
    "scaled.json": json.dumps(scaled).encode(),
    "two_of_two.json": json.dumps(dict(PARTIAL, shard={"count": 2, "index": 2})).encode(),
    "empty.json": b"{}",
})
