"""LoLA packet decoding against packets built here, independently of msgpack-c: with
Debian's python3-msgpack, from LoLA's published field names, sizes and joint order
(docs/sources.md §3.5: the RoboCup SPL teams' LoLA clients). Drives build/.../lola-decode
(tests/lola/lola_decode.c, the program's own decoder) and checks what it makes of them.

usage: packets.py LOLA_DECODE WORKDIR      (exit 0 when every check passes)
"""
import json
import os
import struct
import subprocess
import sys

import msgpack

DECODE, WORK = sys.argv[1], sys.argv[2]
os.makedirs(WORK, exist_ok=True)

# LoLA's joint order (25 joints: one HipYawPitch, the hands last) and the controller's
# (NAOqi's body order without the hands, both HipYawPitch entries).
LOLA_JOINTS = ["HeadYaw", "HeadPitch", "LShoulderPitch", "LShoulderRoll", "LElbowYaw",
               "LElbowRoll", "LWristYaw", "LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch",
               "LAnklePitch", "LAnkleRoll", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch",
               "RAnkleRoll", "RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll",
               "RWristYaw", "LHand", "RHand"]
CTL_JOINTS = ["HeadYaw", "HeadPitch", "LShoulderPitch", "LShoulderRoll", "LElbowYaw",
              "LElbowRoll", "LWristYaw", "LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch",
              "LAnklePitch", "LAnkleRoll", "RHipYawPitch", "RHipRoll", "RHipPitch", "RKneePitch",
              "RAnklePitch", "RAnkleRoll", "RShoulderPitch", "RShoulderRoll", "RElbowYaw",
              "RElbowRoll", "RWristYaw"]
# the sensor map's keys and element counts
SIZES = {"Stiffness": 25, "Position": 25, "Temperature": 25, "Current": 25, "Battery": 4,
         "Accelerometer": 3, "Gyroscope": 3, "Angles": 2, "Sonar": 2, "FSR": 8, "Touch": 14,
         "Status": 25, "RobotConfig": 4}
VERDICT = {0: "ok", 1: "incomplete", 2: "garbled", 3: "missing key", 4: "bad size", 5: "not a number"}
G = 9.81
failures = []


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def F(xs):  # the decoder prints each float with 9 digits: back to the float it was
    return [f32(x) for x in xs]


def check(cond, what):
    print("packets: %-4s %s" % ("ok" if cond else "FAIL", what))
    if not cond:
        failures.append(what)


def lola_packet(**over):
    p = {
        "RobotConfig": ["P0000073A07S94700017", "6.0.0", "P0000074A05S93M00061", "6.0.0"],
        "Accelerometer": [0.125, -0.25, -9.7],   # raw LoLA: -g on z upright (lola.acc_sign -1)
        "Angles": [0.01, -0.02],
        "Battery": [0.9, 0.0, -0.5, 35.0],
        "Current": [0.05] * 25,
        "FSR": [0.61, 0.7, 0.5, -0.004, 0.66, 0.0, 0.52, 0.58],   # kg; a slightly negative one
        "Gyroscope": [0.001, -0.002, 0.003],
        "Position": [0.01 * i + 0.001 for i in range(25)],
        "Sonar": [2.55, 0.33],
        "Stiffness": [1.0] * 25,
        "Temperature": [30.0 + i for i in range(25)],
        "Touch": [0.0] * 14,
        "Status": [i % 3 for i in range(25)],
    }
    p.update(over)
    for k in [k for k, v in p.items() if v is None]:
        del p[k]
    return p


def decode(name, data):
    path = os.path.join(WORK, name + ".bin")
    with open(path, "wb") as f:
        f.write(data)
    out = subprocess.run([DECODE, "sensor", path], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


# 1. LoLA's packet, float32 as LoLA writes it: every field where the controller wants it
pkt = lola_packet()
raw = msgpack.packb(pkt, use_single_float=True)
r = decode("lola", raw)
check(r["verdict"] == 0 and r["used"] == len(raw), "LoLA's packet (%d bytes, float32) decodes" % len(raw))
want_j = [f32(pkt["Position"][LOLA_JOINTS.index(n if n != "RHipYawPitch" else "LHipYawPitch")])
          for n in CTL_JOINTS]
check(F(r["joint_rad"]) == want_j, "joints in the controller's order, RHipYawPitch = LoLA's one HipYawPitch")
want_f = [f32(max(0.0, f32(kg)) * G) for kg in pkt["FSR"]]
check(F(r["fsr_n"]) == want_f, "FSR kg -> N (x 9.81, the negative reading clipped to 0)")
check(F(r["acc_m_s2"]) == [-f32(a) for a in pkt["Accelerometer"]], "accelerometer negated (lola.acc_sign -1)")
check(F(r["gyro_rad_s"]) == [f32(a) for a in pkt["Gyroscope"]], "gyroscope as it is")
check(F(r["torso_angle_rad"]) == [f32(a) for a in pkt["Angles"]], "Angles -> torso roll, pitch")
check(r["status"] == pkt["Status"], "Status integers")

# 2. the same in float64, integers, another key order, an unknown key: the same frame
pkt64 = dict(reversed(list(pkt.items())))
pkt64["Future"] = {"a": 1}
r2 = decode("lola64", msgpack.packb(pkt64, use_single_float=False))
check(r2["verdict"] == 0 and F(r2["fsr_n"]) == [f32(max(0.0, kg) * G) for kg in pkt["FSR"]],
      "float64, reversed key order and an unknown key: accepted (FSR in double)")
ints = lola_packet(Position=[0] * 25, Angles=[0, 0])
r3 = decode("ints", msgpack.packb(ints, use_single_float=True))
check(r3["verdict"] == 0 and r3["joint_rad"] == [0.0] * 24, "integers where floats are: accepted")

# 3. what is rejected, and why
for key in ("Position", "FSR", "Accelerometer", "Gyroscope", "Angles"):
    r = decode("missing_" + key, msgpack.packb(lola_packet(**{key: None}), use_single_float=True))
    check(VERDICT[r["verdict"]] == "missing key" and r["key"] == key, "a packet without %s: missing key %s" % (key, r["key"]))
for key in ("Stiffness", "Temperature", "Battery", "Touch", "Sonar", "Status", "Current", "RobotConfig"):
    r = decode("optional_" + key, msgpack.packb(lola_packet(**{key: None}), use_single_float=True))
    check(r["verdict"] == 0, "a packet without %s (not needed): accepted" % key)
r = decode("short_pos", msgpack.packb(lola_packet(Position=[0.0] * 24), use_single_float=True))
check(VERDICT[r["verdict"]] == "bad size" and r["key"] == "Position", "Position of 24: bad size")
bad = lola_packet()
bad["FSR"] = [0.1] * 7 + ["x"]
r = decode("nan_fsr", msgpack.packb(bad, use_single_float=True))
check(VERDICT[r["verdict"]] == "not a number" and r["key"] == "FSR" and r["index"] == 7, "a string in FSR[7]: not a number")
r = decode("truncated", raw[: len(raw) // 2])
check(VERDICT[r["verdict"]] == "incomplete", "the first half of a packet: incomplete")
r = decode("list", msgpack.packb([1, 2, 3]))
check(VERDICT[r["verdict"]] == "garbled", "an array, not a map: garbled")
r = decode("huge", b"\x81\xa3abc\xdd\x7f\xff\xff\xff")
check(VERDICT[r["verdict"]] == "garbled", "an array claiming 2^31 elements: garbled (nothing allocated)")
r = decode("c1", b"\x81\xa3abc\xc1")
check(VERDICT[r["verdict"]] == "garbled", "the never-used byte 0xc1: garbled")
r = decode("intkeys", msgpack.packb({1: [0.0] * 25}))
check(VERDICT[r["verdict"]] == "garbled", "a map with integer keys: garbled")


# 4. the stream: several maps in one read, one split over two, a short one, garbage
def stream(ms, *chunks):
    paths = []
    for i, c in enumerate(chunks):
        p = os.path.join(WORK, "chunk%d.bin" % i)
        with open(p, "wb") as f:
            f.write(c)
        paths.append(p)
    out = subprocess.run([DECODE, "stream", str(ms)] + paths, capture_output=True, text=True, check=True)
    return out.stdout.split("\n")[:-1]


check(stream(1, raw + raw) == ["ok", "ok", "short 0"], "two packets in one read: both")
check(stream(1, raw[:300], raw[300:]) == ["ok", "short 0"], "one packet over two reads 1 ms apart: one")
check(stream(20, raw[:300], raw) == ["ok", "short 1"], "a short packet, the next one 20 ms later: dropped, then the next")
junk = stream(1, bytes(range(0x20, 0x60)) + raw)
check(junk[-2:] == ["ok", "short 0"] and all(v in ("garbled", "missing", "other") for v in junk[:-2]),
      "garbage before a packet: skipped (%d rejections), then the packet" % (len(junk) - 2))

# 5. what the program writes: an actuator map of Position and Stiffness, 25 float32 each
ap = os.path.join(WORK, "actuator.bin")
subprocess.run([DECODE, "actuator", ap], check=True)
data = open(ap, "rb").read()
a = msgpack.unpackb(data)
check(sorted(a) == ["Position", "Stiffness"] and all(len(a[k]) == 25 for k in a), "actuator map: Position, Stiffness, 25 each")
check(data.count(b"\xca") >= 50 and len(data) == 1 + 9 + 3 + 10 + 3 + 50 * 5, "actuator floats are float32 (%d bytes)" % len(data))
check(a["Position"] == [f32(f32(f32(0.01) * i) - f32(0.1)) for i in range(25)] and
      a["Stiffness"] == [f32(i / 24.0) for i in range(25)], "actuator values, bit for bit")
# 6. the bench's sensor map: every LoLA key with its size; the FSRs as float64
bp = os.path.join(WORK, "bench_sensor.bin")
subprocess.run([DECODE, "bench-sensor", bp], check=True)
b = msgpack.unpackb(open(bp, "rb").read())
check(sorted(b) == sorted(SIZES) and all(len(b[k]) == n for k, n in SIZES.items()), "bench sensor map: LoLA's 13 keys and sizes")
check(abs(b["Accelerometer"][2] + 9.75) < 1e-6, "bench accelerometer in LoLA's sign (-g up)")
check(all(abs(b["FSR"][i] * G - (1.1 * i + 0.3)) < 1e-5 for i in range(8)), "bench FSRs in kg")

print("packets: %d failed" % len(failures))
sys.exit(1 if failures else 0)
