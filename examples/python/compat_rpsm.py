#!/usr/bin/python3
"""The authors' evaluation loop switched to orpose with one import.

For each frame of a simulated dataset it calls `orpose.compat.rpsm` with the arguments the
reference's evaluation passes to its `rpsm()` (camera dicts, heatmaps, SimpleBaseline boxes,
the ground-truth root as grid centre, each frame's true limb lengths, the IMU bone vectors),
scores the poses, then runs the matching experiment config with `orpose.run` and prints both
MPJPEs (they are equal: the same solver on the same inputs).

  PYTHONPATH=build/python /usr/bin/python3 examples/python/compat_rpsm.py \
      --data data/builtin.h5 [--frames 40] [--no_imu]
"""

import argparse
import os
import tempfile

import numpy as np

import orpose
from orpose import compat  # in the reference: from multiviews.pictorial import rpsm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
IMAGE_SIZE = (256, 256)  # the network input of the reference (NETWORK.IMAGE_SIZE)


def reference_camera(camera):
    """The reference's camera dict (plus the model and size it cannot express otherwise)."""
    return {"R": camera.R, "T": camera.T.reshape(3, 1), "fx": camera.fx, "fy": camera.fy,
            "cx": camera.cx, "cy": camera.cy, "k": np.reshape(camera.k, (3, 1)),
            "p": np.reshape(camera.p, (2, 1)), "distortion": camera.distortion,
            "width": camera.width, "height": camera.height}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", default=os.path.join(ROOT, "data", "builtin.h5"))
    parser.add_argument("--frames", type=int, default=40, help="first N frames (-1: all)")
    parser.add_argument("--no_imu", action="store_true", help="psm instead of orpsm")
    args = parser.parse_args()

    dataset = orpose.Dataset(args.data)
    skeleton = dataset.skeleton
    cams = [reference_camera(c) for c in dataset.cameras]
    heatmap_size = dataset.heatmap_size[::-1]  # (width, height)
    count = len(dataset) if args.frames < 0 else min(args.frames, len(dataset))
    try:
        import torch  # the reference's tensors; orpose reads them through numpy
    except ImportError:
        torch = None

    poses, truths = [], []
    for k in range(count):
        frame = dataset[k]
        truth = frame["ground_truth"]
        heatmaps = torch.as_tensor(frame["heatmaps"]) if torch else frame["heatmaps"]
        boxes = [compat.box_from_crop(crop, IMAGE_SIZE, heatmap_size) for crop in frame["crops"]]
        limb_length = {(int(p), int(c)): float(np.linalg.norm(truth[c] - truth[p]))
                       for p, c in skeleton.bones}
        reference_bone_ids = [3, 4, 5, 6, 11, 12, 13, 14]  # totalcapture_body.py's imubone
        bone_vectors = dict(zip(reference_bone_ids, frame["imu_directions"]))
        pose = compat.rpsm(cams=cams, heatmaps=heatmaps, boxes=boxes, grid_center=truth[0],
                           limb_length=limb_length, pairwise_constraint=None, config=None,
                           image_size=IMAGE_SIZE, do_bone_vectors=not args.no_imu,
                           bone_vectors=bone_vectors)
        poses.append(pose)
        truths.append(truth)
    compat_errors = orpose.pose_errors(np.stack(poses), np.stack(truths), skeleton)

    config = "tc_psm_reference.yaml" if args.no_imu else "tc_orpsm_authors.yaml"
    with tempfile.TemporaryDirectory() as out:
        metrics = orpose.run(os.path.join(ROOT, "configs", "experiments", config),
                             [f"frames={{start: 0, count: {count}, step: 1}}"],
                             data=args.data, out=out)
    print(f"{count} frames of {args.data}")
    mpjpe = compat_errors["mpjpe_mm"]["Mean (All)"]
    print(f"orpose.compat.rpsm            MPJPE (All) {mpjpe:.2f} mm")
    print(f"orpose run {config:22s} MPJPE (All) {metrics['mpjpe_mm']['Mean (All)']:.2f} mm")


if __name__ == "__main__":
    main()
