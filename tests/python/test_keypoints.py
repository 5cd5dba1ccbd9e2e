"""Keypoints in the Python module: a keypoint-only dataset written and read back (h5py as the
independent reader), frames' keypoints as numpy, and solves from keypoints equal to `orpose
run` on the same file."""

import h5py
import numpy as np
import pytest

import orpose
from conftest import orpose_cli

KEYPOINT_PIPELINE = """
- {type: triangulate, observations: keypoints}
- type: ceres_refine
  data_term: keypoint
  observations: keypoints
  keypoint: {weight: 1.0, sigma_px: 4, loss: huber, loss_scale: 2.0}
  limb_length: {weight: 1.0, sigma_mm: 20, loss: none}
"""


def project_keypoints(cameras, joints, rng):
    """[V, J, 3]: each camera's projection of the joints with a confidence in [0.5, 1];
    joints behind a camera and one joint in ten at random are not detected (NaN)."""
    views = []
    for camera in cameras:
        pixels, valid = camera.project(joints)
        confidence = rng.uniform(0.5, 1.0, len(joints))
        view = np.column_stack([pixels, confidence])
        missing = ~valid | (rng.uniform(size=len(joints)) < 0.1)
        view[missing, :2] = np.nan
        views.append(view)
    return np.stack(views)


@pytest.fixture(scope="module")
def keypoint_dataset(dataset_path, workdir):
    source = orpose.Dataset(dataset_path)
    frames = list(source)
    rng = np.random.default_rng(7)
    keypoints = np.stack([project_keypoints(source.cameras, f["ground_truth"], rng)
                          for f in frames])
    path = workdir / "keypoints_only.h5"
    orpose.write_dataset(path, source.cameras, source.skeleton, keypoints=keypoints,
                         ground_truth=np.stack([f["ground_truth"] for f in frames]),
                         bone_length_template=source.bone_length_template,
                         sequences=[f["sequence"] for f in frames])
    return path, keypoints


def test_keypoints_read_as_h5py_reads_them(keypoint_dataset):
    path, written = keypoint_dataset
    dataset = orpose.Dataset(path)
    assert dataset.has_keypoints and not dataset.has_heatmaps
    assert dataset.heatmap_size == (64, 64)  # the rendering's size
    with h5py.File(path, "r") as f:
        stored = f["/frames/keypoints"][()]
        assert "/frames/heatmaps" not in f
    assert stored.shape == written.shape == (len(dataset), 4, 16, 3)
    np.testing.assert_array_equal(np.isnan(stored), np.isnan(written))
    np.testing.assert_array_equal(np.nan_to_num(stored), np.nan_to_num(written))
    for k in (0, len(dataset) - 1):
        frame = dataset[k]
        assert frame["keypoints"].dtype == np.float64
        np.testing.assert_array_equal(np.nan_to_num(frame["keypoints"]), np.nan_to_num(stored[k]))
        assert frame["heatmaps_from_keypoints"]
        assert frame["heatmaps"].shape == (4, 16, 64, 64)
        np.testing.assert_array_equal(np.nan_to_num(dataset.metadata(k)["keypoints"]),
                                      np.nan_to_num(stored[k]))
    assert orpose.Dataset(path.parent / "builtin_small.h5")[0]["keypoints"] is None


def test_solves_from_keypoints_equal_orpose_run(keypoint_dataset, workdir):
    path, written = keypoint_dataset
    config = workdir / "keypoints.yaml"
    config.write_text("dataset: keypoints_only.h5\nfusion: {type: none}\npipeline:"
                      + KEYPOINT_PIPELINE.replace("\n", "\n  "))
    out = workdir / "keypoints_run"
    orpose_cli("run", "--config", str(config), "--out", str(out), "--threads", "1")
    with h5py.File(out / "predictions.h5", "r") as f:
        run_joints = f["/joints_mm"][()]  # [S, F, J, 3]
    dataset = orpose.Dataset(path)
    pipeline = orpose.Pipeline.for_dataset(KEYPOINT_PIPELINE, dataset)
    assert pipeline.stages == ["triangulate", "ceres_refine"]
    errors = []
    for k in range(len(dataset)):
        frame = dataset[k]
        from_frame = pipeline.solve(frame)
        # The keypoints alone: the maps are rendered as the reader renders them.
        alone = pipeline.solve(keypoints=written[k], ground_truth=frame["ground_truth"])
        for s in range(2):
            np.testing.assert_array_equal(from_frame["stages"][s]["joints"], run_joints[s, k])
            np.testing.assert_array_equal(alone["stages"][s]["joints"], run_joints[s, k])
        errors.append(np.linalg.norm(from_frame["joints"] - frame["ground_truth"], axis=1).mean())
    # Noise-free keypoints, a tenth of them missing: exact where a pose was found.
    assert np.isfinite(errors).sum() >= len(errors) // 2
    assert np.nanmax(errors) < 1e-3  # mm


def test_bad_keypoints_raise_with_the_field(keypoint_dataset, dataset_path):
    path, written = keypoint_dataset
    dataset = orpose.Dataset(path)
    pipeline = orpose.Pipeline.for_dataset(KEYPOINT_PIPELINE, dataset)
    with pytest.raises(ValueError, match=r"keypoints: expected shape \[V, J, 3\]"):
        pipeline.solve(keypoints=written[0, :, :5])
    negative = written[0].copy()
    negative[1, 2, 2] = -1.0
    with pytest.raises(ValueError, match="keypoints: view 1, joint 2 .*confidence >= 0"):
        pipeline.solve(keypoints=negative)
    with pytest.raises(ValueError, match="heatmaps .* or keypoints"):
        pipeline.solve(imu_directions=dataset[0]["imu_directions"])
    source = orpose.Dataset(dataset_path)
    with pytest.raises(ValueError, match="heatmaps .*keypoints, or both"):
        orpose.write_dataset(path.parent / "none.h5", source.cameras, source.skeleton)
    assert not (path.parent / "none.h5").exists()
