#!/usr/bin/python3
"""A stand-in for a real IMU recording, and the noise-model fit measured against it.

There is no real IMU recording on this machine. This script makes a "real-like" one from the
true limb directions of the CMU clips (a dataset made with ideal IMUs, by default
data/tc_like_ideal.h5 from configs/sim/totalcapture_like_ideal_imu.yaml) with a noise process
that is NOT the simulator's model (sim/imu_model.h), then

  1. fits the simulator's per-sensor noise values to the recording of one clip
     (`orpose synth --fit_imu`), and
  2. compares the fitted model with the recording of every other clip (`--check_imu`),

and writes the per-sensor mean and p95 angular errors (recorded vs the model's expectation)
to results/imu_reallike/imu_fit.md.

The stand-in process, per sensor b (fixed per sensor across clips: one sensor suit), at each
frame with true direction d:
  - mounting: a fixed 3D rotation of the sensor in the limb frame (x = d, y = Z × d
    normalised, z = x × y) about a random axis by 3–7°;
  - heading: an integrated gyro bias (±0.05–0.15 °/s per sensor) plus a random walk
    (0.3 °/√s), pulled towards a magnetic reference (rate 0.05 /s) that jumps at Poisson times
    (0.1 /s) by N(0, 4°) — bias-driven drift with steps, not an Ornstein–Uhlenbeck walk;
  - inclination: an error growing with the limb's angular speed (0.02 s · ω, capped at 8°)
    in the plane of motion, plus an AR(1) wobble (τ = 1 s, 0.8°);
  - heavy tails: per-frame Student-t noise (ν = 3, scale 0.5°) per axis, and bursts (0.4 % of
    frames start one; 0.3 s) of a 10–20° error about a random axis.
Seeded (--seed); deterministic.

  /usr/bin/python3 scripts/imu_reallike.py [--truth data/tc_like_ideal.h5] [--fit-clip NAME]
"""

import argparse
import os
import re
import subprocess
import sys

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(ROOT, "configs/sim/totalcapture_like.yaml")
IDEAL_CONFIG = os.path.join(ROOT, "configs/sim/totalcapture_like_ideal_imu.yaml")


def rotation(vectors):
    """Rotation matrices (..., 3, 3) from rotation vectors (..., 3) (Rodrigues)."""
    angle = np.linalg.norm(vectors, axis=-1, keepdims=True)
    axis = np.where(angle > 1e-15, vectors / np.maximum(angle, 1e-300), 0.0)
    k = np.zeros(vectors.shape[:-1] + (3, 3))
    k[..., 0, 1], k[..., 0, 2] = -axis[..., 2], axis[..., 1]
    k[..., 1, 0], k[..., 1, 2] = axis[..., 2], -axis[..., 0]
    k[..., 2, 0], k[..., 2, 1] = -axis[..., 1], axis[..., 0]
    a = angle[..., None]
    return np.eye(3) + np.sin(a) * k + (1.0 - np.cos(a)) * (k @ k)


def limb_frames(d):
    """(F, 3, 3) frames with columns x = d, y = Z × d (normalised), z = x × y."""
    up = np.array([0.0, 0.0, 1.0])
    y = np.cross(up, d)
    small = np.linalg.norm(y, axis=1) < 1e-3
    y[small] = np.cross(np.array([1.0, 0.0, 0.0]), d[small])
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    z = np.cross(d, y)
    return np.stack([d, y, z], axis=2)


def sensor_suit(num_sensors, rng):
    """The per-sensor constants of the stand-in process."""
    axes = rng.normal(size=(num_sensors, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    mounting = axes * np.radians(rng.uniform(3.0, 7.0, size=(num_sensors, 1)))
    bias = np.radians(rng.uniform(0.05, 0.15, num_sensors) * rng.choice([-1, 1], num_sensors))
    return {"mounting": rotation(mounting), "gyro_bias": bias}


def real_like(d, dt, suit, b, rng):
    """The stand-in recording of sensor b for true directions d (F, 3); NaN rows kept."""
    frames = len(d)
    valid = np.all(np.isfinite(d), axis=1)
    d = np.where(valid[:, None], d, np.array([1.0, 0.0, 0.0]))
    frame = limb_frames(d)
    # Mounting: the sensor's limb axis, fixed in the limb frame.
    measured = np.einsum("fij,j->fi", frame, suit["mounting"][b] @ np.array([1.0, 0.0, 0.0]))
    # Heading: gyro bias + random walk, pulled towards a jumping magnetic reference.
    psi, reference = np.radians(rng.normal(0.0, 2.0)), 0.0
    heading = np.empty(frames)
    for f in range(frames):
        if rng.random() < 0.1 * dt:
            reference += np.radians(rng.normal(0.0, 4.0))
        psi += (suit["gyro_bias"][b] - 0.05 * (psi - reference)) * dt
        psi += np.radians(0.3) * np.sqrt(dt) * rng.normal()
        heading[f] = psi
    # Inclination: dynamic error along the motion, plus a slow wobble.
    velocity = np.gradient(d, dt, axis=0)
    speed = np.linalg.norm(velocity, axis=1)
    along = np.cross(d, np.where(speed[:, None] > 1e-9, velocity, 0.0))
    along_norm = np.linalg.norm(along, axis=1, keepdims=True)
    along = np.where(along_norm > 1e-9, along / np.maximum(along_norm, 1e-300), 0.0)
    dynamic = along * np.minimum(np.radians(8.0), 0.02 * speed)[:, None]
    wobble = np.zeros((frames, 3))
    a = np.exp(-dt / 1.0)
    state = rng.normal(size=3) * np.radians(0.8)
    for f in range(frames):
        state = a * state + np.sqrt(1 - a * a) * np.radians(0.8) * rng.normal(size=3)
        wobble[f] = state
    tails = np.radians(0.5) * rng.standard_t(3.0, size=(frames, 3))
    bursts = np.zeros((frames, 3))
    f = 0
    while f < frames:
        if rng.random() < 0.004:
            axis = rng.normal(size=3)
            axis /= np.linalg.norm(axis)
            length = max(1, int(round(0.3 / dt)))
            bursts[f:f + length] = axis * np.radians(rng.uniform(10.0, 20.0))
            f += length
        else:
            f += 1
    turn = rotation(dynamic + wobble + tails + bursts)
    measured = np.einsum("fij,fj->fi", turn, measured)
    zturn = rotation(np.outer(heading, [0.0, 0.0, 1.0]))
    measured = np.einsum("fij,fj->fi", zturn, measured)
    measured /= np.linalg.norm(measured, axis=1, keepdims=True)
    measured[~valid] = np.nan
    return measured


def synth(args, overrides, extra):
    command = [args.orpose, "synth", "--config", CONFIG] + extra
    for override in overrides:
        command += ["--set", override]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"{' '.join(command)} failed:\n{result.stdout}{result.stderr}")
    return result.stdout


def table(output):
    """sensor → (recorded mean, model mean, recorded p95, model p95) from the comparison."""
    rows = {}
    for line in output.splitlines():
        m = re.match(r"^(\S+-\S+)\s+([-\d.nan]+)\s+([-\d.nan]+)\s+\S+\s+([-\d.nan]+)\s+([-\d.nan]+)",
                     line)
        if m:
            rows[m.group(1)] = tuple(float(m.group(i)) for i in range(2, 6))
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--truth", default=os.path.join(ROOT, "data/tc_like_ideal.h5"))
    parser.add_argument("--orpose", default=os.path.join(ROOT, "build/bin/orpose"))
    parser.add_argument("--out", default=os.path.join(ROOT, "results/imu_reallike"))
    parser.add_argument("--fit-clips", default="cmu_walking_train1",
                        help="comma-separated sequences to fit on; the others are the check")
    parser.add_argument("--fps", type=float, default=24.0, help="frame rate of the dataset")
    parser.add_argument("--rounds", type=int, default=12)
    parser.add_argument("--seed", type=int, default=11)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if not os.path.exists(args.truth):
        print(f"{args.truth} is absent: making it with {IDEAL_CONFIG}")
        subprocess.run([args.orpose, "synth", "--config", IDEAL_CONFIG, "--out", args.truth],
                       check=True)
    with h5py.File(args.truth, "r") as f:
        config = f.attrs["generator_config"]
        config = config.decode() if isinstance(config, bytes) else config
        if "mode: ideal" not in config.split("imu:")[-1].split("\n", 8)[1] + config:
            sys.exit(f"{args.truth}: not made with imu.mode ideal")
        names = [n.decode() for n in f["labels/sequences"][()]]
        sequence_id = f["frames/sequence_id"][()]
        truth = f["frames/imu_directions"][()]
    rng = np.random.default_rng(args.seed)
    suit = sensor_suit(truth.shape[1], rng)
    paths = {}
    for s, name in enumerate(names):
        d = truth[sequence_id == s]
        recording = np.stack([real_like(d[:, b], 1.0 / args.fps, suit, b, rng)
                              for b in range(truth.shape[1])], axis=1)
        paths[name] = os.path.join(args.out, name + ".npy")
        np.save(paths[name], recording)
    fit_clips = args.fit_clips.split(",")
    for clip in fit_clips:
        if clip not in names:
            sys.exit(f"--fit-clips {clip}: not a sequence of {args.truth}: {names}")

    def only(clips):
        files = ", ".join(f"{{sequence: {c}, path: {paths[c]}, rows: generated}}" for c in clips)
        overrides = ["imu.mode=file", f"imu.files=[{files}]"]
        for k, name in enumerate(names):
            if name not in clips:
                overrides.append(f"motion.sources[{k}].use=train")
        return overrides

    fitted = os.path.join(args.out, "fitted_imu.yaml")
    fit_output = synth(args, only(fit_clips), ["--fit_imu", str(args.rounds), "--out", fitted])
    fit_label = "+".join(fit_clips) + " (fit)"
    results = {fit_label: table(fit_output)}
    for name in names:
        if name not in fit_clips:
            results[name] = table(synth(args, only([name]), ["--check_imu", fitted]))
    lines = [f"Stand-in recording (scripts/imu_reallike.py, seed {args.seed}), NOT a real one; "
             f"model fitted on {'+'.join(fit_clips)} ({args.rounds} rounds), written to {fitted}.",
             "Per sensor: recorded / model (expected over 16 simulations), degrees.", "",
             "| clip | sensor | mean rec | mean model | diff | p95 rec | p95 model | diff |",
             "|---|---|---|---|---|---|---|---|"]
    worst = {}
    for name, rows in results.items():
        label = name
        for sensor, (mr, mm, pr, pm) in rows.items():
            lines.append(f"| {label} | {sensor} | {mr:.2f} | {mm:.2f} | {mm - mr:+.2f} | "
                         f"{pr:.2f} | {pm:.2f} | {pm - pr:+.2f} |")
            worst[name] = max(worst.get(name, (0, 0))[0], abs(mm - mr)), \
                max(worst.get(name, (0, 0))[1], abs(pm - pr))
    lines += ["", "| clip | largest |mean diff| | largest |p95 diff| |", "|---|---|---|"]
    for name, (wm, wp) in worst.items():
        lines.append(f"| {name} | {wm:.2f} | {wp:.2f} |")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "imu_fit.md"), "w") as out:
        out.write(text)
    print(fit_output.split("fitted noise model")[0], end="")
    print(text)


if __name__ == "__main__":
    main()
