"""orpose.compat (the authors' rpsm() and ORN interface) against orpose's own solvers and
fusion, and the example that switches their evaluation loop to it."""

import os
import subprocess

import numpy as np
import pytest

import orpose
from orpose import compat
from conftest import BUILD, ROOT, run_cli

IMAGE_SIZE = (256, 256)
REFERENCE_IMU_BONES = [3, 4, 5, 6, 11, 12, 13, 14]  # totalcapture_body.py, in our IMU order


def reference_camera(camera):
    return {"R": camera.R, "T": camera.T.reshape(3, 1), "fx": camera.fx, "fy": camera.fy,
            "cx": camera.cx, "cy": camera.cy, "k": np.reshape(camera.k, (3, 1)),
            "p": np.reshape(camera.p, (2, 1)), "distortion": camera.distortion,
            "width": camera.width, "height": camera.height}


def rpsm_inputs(dataset, frame):
    truth = frame["ground_truth"]
    limb_length = {(int(p), int(c)): float(np.linalg.norm(truth[c] - truth[p]))
                   for p, c in dataset.skeleton.bones}
    return dict(cams=[reference_camera(c) for c in dataset.cameras], heatmaps=frame["heatmaps"],
                grid_center=truth[0], limb_length=limb_length)


@pytest.mark.parametrize("config,with_imu", [("tc_orpsm_authors.yaml", True),
                                             ("tc_psm_reference.yaml", False)])
def test_rpsm_equals_orpose_run_with_the_reference_protocol(dataset_path, workdir, config,
                                                            with_imu):
    run = run_cli(workdir, dataset_path, f"configs/experiments/{config}", config)
    import h5py
    with h5py.File(run / "predictions.h5", "r") as f:
        joints = f["/joints_mm"][-1]
    dataset = orpose.Dataset(dataset_path)
    heatmap_size = dataset.heatmap_size[::-1]
    for k in range(len(dataset)):
        frame = dataset[k]
        inputs = rpsm_inputs(dataset, frame)
        imu = dict(do_bone_vectors=with_imu,
                   bone_vectors=dict(zip(REFERENCE_IMU_BONES, frame["imu_directions"])))
        exact = compat.rpsm(boxes=[{"crop": c} for c in frame["crops"]], **inputs, **imu)
        np.testing.assert_array_equal(exact, joints[k])
        boxes = [compat.box_from_crop(c, IMAGE_SIZE, heatmap_size) for c in frame["crops"]]
        from_boxes = compat.rpsm(boxes=boxes, image_size=IMAGE_SIZE, **inputs, **imu)
        np.testing.assert_allclose(from_boxes, joints[k], atol=1e-6)


def test_boxes_and_crops_are_inverse():
    crop = compat.crop_from_box([900.0, 500.0], [1.6, 1.6], IMAGE_SIZE, (64, 64))
    # The box centre maps to the heatmap centre and its width (200·scale) to the heatmap's.
    np.testing.assert_allclose(crop @ [900.0, 500.0, 1.0], [32.0, 32.0])
    np.testing.assert_allclose(crop[0, 0] * 320.0, 64.0)
    box = compat.box_from_crop(crop, IMAGE_SIZE, (64, 64))
    np.testing.assert_allclose(box["center"], [900.0, 500.0])
    np.testing.assert_allclose(box["scale"], [1.6, 1.6])


def test_rpsm_reads_the_reference_config_and_a_body_mapping(dataset_path):
    dataset = orpose.Dataset(dataset_path)
    frame = dataset[3]
    inputs = rpsm_inputs(dataset, frame)
    crops = [{"crop": c} for c in frame["crops"]]

    class Section(dict):
        __getattr__ = dict.get

    config = Section(PICT_STRUCT=Section(FIRST_NBINS=8, RECUR_DEPTH=3),
                     NETWORK=Section(IMAGE_SIZE=IMAGE_SIZE))
    coarse = compat.rpsm(boxes=crops, config=config, **inputs)
    fine = compat.rpsm(boxes=crops, **inputs)
    truth = frame["ground_truth"]
    assert np.linalg.norm(fine - truth, axis=1).mean() < np.linalg.norm(coarse - truth,
                                                                         axis=1).mean()

    class Body:  # the reference's HumanBody.skeleton layout (children, imubone per joint)
        skeleton = [{"idx": j, "children": [], "imubone": []} for j in range(16)]

    bones = {(int(p), int(c)): b for (p, c), b in zip(dataset.skeleton.imu_limbs,
                                                       REFERENCE_IMU_BONES)}
    for p, c in dataset.skeleton.bones:
        Body.skeleton[p]["children"].append(int(c))
        Body.skeleton[p]["imubone"].append(bones.get((int(p), int(c)), -1))
    shuffled = dict(reversed(list(zip(REFERENCE_IMU_BONES, frame["imu_directions"]))))
    with_body = compat.rpsm(boxes=crops, do_bone_vectors=True, bone_vectors=shuffled,
                            human_body=Body, **inputs)
    as_array = compat.rpsm(boxes=crops, do_bone_vectors=True,
                           bone_vectors=frame["imu_directions"], **inputs)
    np.testing.assert_array_equal(with_body, as_array)


def test_cam_fusion_equals_orpose_fuse_for_pinhole_cameras(dataset_path):
    dataset = orpose.Dataset(dataset_path)
    skeleton, lengths = dataset.skeleton, dataset.bone_length_template
    cameras = [orpose.Camera.from_dict({**c.to_dict(), "distortion": "none"})
               for c in dataset.cameras]
    frames = [dataset[0], dataset[7]]
    views = len(cameras)
    heatmaps = np.concatenate([f["heatmaps"] for f in frames])  # [B·V, J, H, W]
    affine = np.concatenate([np.concatenate([f["crops"], np.tile([0.0, 0.0, 1.0], (views, 1, 1))],
                                            axis=1) for f in frames])
    intri = np.stack([[[c.fx, 0, c.cx], [0, c.fy, c.cy], [0, 0, 1]] for c in cameras] * 2)
    rotation = np.stack([c.R for c in cameras] * 2)
    center = np.stack([c.T.reshape(3, 1) for c in cameras] * 2)
    bone_of = {(int(p), int(c)): b for b, (p, c) in enumerate(skeleton.bones)}
    imu_lengths = np.array([lengths[bone_of[(int(p), int(c))]] for p, c in skeleton.imu_limbs])
    vectors = np.stack([f["imu_directions"] * imu_lengths[:, None] for f in frames])
    options = dict(depth_samples=40, depth_range_mm=(500.0, 8000.0))
    fusion = compat.CamFusion(views, bone_lengths=lengths, use_vector_lengths=False, **options)
    out = fusion(heatmaps, affine, intri, rotation, center, vectors)
    by_vector_lengths = compat.CamFusion(views, **options)(heatmaps, affine, intri, rotation,
                                                           center, vectors)
    for b, frame in enumerate(frames):
        expected = orpose.fuse(frame["heatmaps"], cameras, frame["crops"],
                               frame["imu_directions"], skeleton=skeleton, bone_lengths=lengths,
                               **options)
        np.testing.assert_array_equal(out[b * views:(b + 1) * views], expected)
        np.testing.assert_allclose(by_vector_lengths[b * views:(b + 1) * views], expected,
                                   atol=1e-5)


def test_the_compat_example_prints_the_same_mpjpe_as_orpose_run(dataset_path):
    completed = subprocess.run(
        ["/usr/bin/python3", os.path.join(ROOT, "examples", "python", "compat_rpsm.py"),
         "--data", str(dataset_path), "--frames", "-1"],
        capture_output=True, text=True,
        env={**os.environ, "PYTHONPATH": os.path.join(BUILD, "python")})
    assert completed.returncode == 0, completed.stderr
    lines = [l for l in completed.stdout.splitlines() if "MPJPE" in l]
    assert len(lines) == 2
    assert lines[0].split("MPJPE (All)")[1] == lines[1].split("MPJPE (All)")[1], lines
