"""The orpose Python module against the C++ CLI on the same data: datasets read and written
(h5py as the independent reader), solver results equal to `orpose run`'s predictions.h5,
the ORN fusion equal to the run's, the metrics dict, and exceptions for bad input."""

import json
import os
import subprocess
import threading
import time

import h5py
import numpy as np
import pytest

import orpose
from conftest import BUILD, ROOT, orpose_cli, run_cli

DEMO_PIPELINE = "[{type: triangulate}, {type: orpsm}]"  # configs/experiments/demo.yaml


def predictions(run_dir):
    with h5py.File(run_dir / "predictions.h5", "r") as f:
        return (list(f["/stage_names"].asstr()[()]), f["/joints_mm"][()], f["/confidence"][()],
                f["/frames/frame_index"][()])


def assert_tables_close(actual, written):
    """metrics.json holds 4 decimals; same keys, None in the same cells."""
    assert actual.keys() == written.keys()
    for key, value in actual.items():
        if isinstance(value, dict):
            assert_tables_close(value, written[key])
        elif value is None or written[key] is None:
            assert value is None and written[key] is None, key
        else:
            assert abs(value - written[key]) <= 5.1e-5, (key, value, written[key])


def test_dataset_reads_what_h5py_reads(dataset_path):
    dataset = orpose.Dataset(dataset_path)
    assert dataset.skeleton.name == "totalcapture16"
    assert dataset.heatmap_size == (64, 64)
    with h5py.File(dataset_path, "r") as f:
        assert len(dataset) == len(f["/frames/heatmaps"]) > 12
        assert dataset.joint_names == list(f["/skeleton/joint_names"].asstr()[()])
        np.testing.assert_array_equal(dataset.bone_length_template,
                                      f["/skeleton/bone_length_template_mm"][()])
        for v, camera in enumerate(dataset.cameras):
            np.testing.assert_array_equal(camera.R, f["/cameras/cam_from_world"][v])
            np.testing.assert_array_equal(camera.T, f["/cameras/center_in_world_mm"][v])
            assert [camera.fx, camera.fy, camera.cx, camera.cy] == list(
                f["/cameras/intrinsics"][v])
            assert camera.distortion == f["/cameras/distortion_model"].asstr()[v]
        for k in (0, 5, len(dataset) - 1):
            frame = dataset[k]
            assert frame["index"] == k
            assert frame["heatmaps"].dtype == np.float32
            np.testing.assert_array_equal(frame["heatmaps"], f["/frames/heatmaps"][k])
            np.testing.assert_array_equal(frame["crops"], f["/frames/heatmap_from_image"][k])
            np.testing.assert_array_equal(frame["imu_directions"],
                                          f["/frames/imu_directions"][k])
            np.testing.assert_array_equal(frame["ground_truth"], f["/frames/ground_truth_mm"][k])
    assert dataset[-1]["index"] == len(dataset) - 1
    assert [frame["index"] for frame in dataset] == list(range(len(dataset)))
    assert "heatmaps" not in dataset.metadata(3)
    with pytest.raises(IndexError):
        dataset[len(dataset)]


def test_write_dataset_round_trip(dataset_path, workdir):
    dataset = orpose.Dataset(dataset_path)
    frames = list(dataset)
    out = workdir / "written.h5"
    orpose.write_dataset(out, dataset.cameras, dataset.skeleton,
                         heatmaps=np.stack([f["heatmaps"] for f in frames]),
                         crops=np.stack([f["crops"] for f in frames]),
                         imu=np.stack([f["imu_directions"] for f in frames]),
                         ground_truth=np.stack([f["ground_truth"] for f in frames]),
                         bone_length_template=dataset.bone_length_template,
                         sequences=[f["sequence"] for f in frames])
    assert "totalcapture16" in orpose_cli("info", "--data", str(out))
    with h5py.File(dataset_path, "r") as a, h5py.File(out, "r") as b:
        for name in ("/frames/heatmaps", "/frames/heatmap_from_image", "/frames/imu_directions",
                     "/frames/ground_truth_mm", "/cameras/cam_from_world",
                     "/cameras/center_in_world_mm", "/cameras/intrinsics",
                     "/cameras/distortion_coefficients", "/skeleton/bone_length_template_mm"):
            np.testing.assert_array_equal(a[name][()], b[name][()], err_msg=name)
    again = orpose.Dataset(out)
    np.testing.assert_array_equal(again[4]["heatmaps"], frames[4]["heatmaps"])


def test_write_dataset_rejects_bad_input_and_leaves_no_file(dataset_path, workdir):
    dataset = orpose.Dataset(dataset_path)
    frame = dataset[0]
    out = workdir / "bad.h5"
    heatmaps = frame["heatmaps"][None].copy()
    heatmaps[0, 1, 2, 3, 4] = np.nan
    with pytest.raises(ValueError, match="expected a finite value"):
        orpose.write_dataset(out, dataset.cameras, dataset.skeleton, heatmaps=heatmaps,
                             crops=frame["crops"][None])
    assert not out.exists()
    with pytest.raises(ValueError, match=r"crops: expected shape \[F, V, 2, 3\]"):
        orpose.write_dataset(out, dataset.cameras, dataset.skeleton,
                             heatmaps=frame["heatmaps"][None], crops=frame["crops"])


def test_pipeline_equals_orpose_run(dataset_path, demo_run):
    stages, joints, confidence, rows = predictions(demo_run)
    dataset = orpose.Dataset(dataset_path)
    pipeline = orpose.Pipeline.for_dataset(DEMO_PIPELINE, dataset)
    assert pipeline.stages == stages == ["triangulate", "orpsm"]
    for r, row in enumerate(rows):
        result = pipeline.solve(dataset[int(row)])
        assert result["has_pose"]
        np.testing.assert_array_equal(result["joints"], joints[-1, r])
        np.testing.assert_array_equal(result["confidence"], confidence[-1, r])
        for s, stage in enumerate(result["stages"]):
            assert stage["type"] == stages[s] and stage["solved"] and stage["error"] is None
            np.testing.assert_array_equal(stage["joints"], joints[s, r])
            assert stage["time_ms"] > 0


def test_pipeline_from_dict_and_yaml_mapping_agree(dataset_path):
    dataset = orpose.Dataset(dataset_path)
    frame = dataset[2]
    as_list = orpose.Pipeline.for_dataset([{"type": "triangulate"}, {"type": "orpsm"}], dataset)
    as_mapping = orpose.Pipeline.for_dataset(
        "pipeline:\n  - {type: triangulate}\n  - {type: orpsm, bins: 16}\n", dataset)
    np.testing.assert_array_equal(as_list.solve(frame)["joints"],
                                  as_mapping.solve(frame)["joints"])


def test_solve_clip_with_a_sequence_stage_equals_orpose_run(dataset_path, workdir):
    # The temporal prior is per second: a dataset without a frame rate gets one (builtin.yaml's
    # 30 Hz motion).
    with open(dataset_path, "rb") as source, open(workdir / "timed.h5", "wb") as copy:
        copy.write(source.read())
    dataset_path = workdir / "timed.h5"
    with h5py.File(dataset_path, "a") as f:
        if "fps" not in f.attrs:
            f.attrs["fps"] = 30.0
    run = run_cli(workdir, dataset_path, "configs/experiments/demo.yaml", "sequence",
                  "pipeline=[{type: triangulate}, {type: sequence_refine}]")
    stages, joints, _, rows = predictions(run)
    dataset = orpose.Dataset(dataset_path)
    pipeline = orpose.Pipeline.for_dataset("[{type: triangulate}, {type: sequence_refine}]",
                                           dataset)
    results = pipeline.solve_clip([dataset[int(row)] for row in rows])
    assert len(results) == len(rows)
    for r, result in enumerate(results):
        assert result["stages"][1]["solved"], result["stages"][1]["error"]
        np.testing.assert_array_equal(result["joints"], joints[-1, r])


def test_fusion_equals_the_run_and_the_fused_pipeline_too(dataset_path, workdir):
    run = run_cli(workdir, dataset_path, "configs/experiments/demo.yaml", "fused",
                  "fusion.type=orn_cross_view", "frames={start: 0, count: 3}")
    stages, joints, _, rows = predictions(run)
    with open(run / "metrics.json") as f:
        metrics = json.load(f)
    dataset = orpose.Dataset(dataset_path)
    fuser = orpose.Fuser(dataset.skeleton, dataset.bone_length_template,
                         {"type": "orn_cross_view"})
    pipeline = orpose.Pipeline.for_dataset(DEMO_PIPELINE, dataset)
    fused, crops, truths = [], [], []
    for r, row in enumerate(rows):
        frame = dataset[int(row)]
        maps = fuser(frame["heatmaps"], dataset.cameras, frame["crops"], frame["imu_directions"])
        assert maps.shape == frame["heatmaps"].shape and maps.dtype == np.float32
        assert not np.array_equal(maps, frame["heatmaps"])
        one_shot = orpose.fuse(frame["heatmaps"], dataset.cameras, frame["crops"],
                               frame["imu_directions"], skeleton=dataset.skeleton,
                               bone_lengths=dataset.bone_length_template)
        np.testing.assert_array_equal(one_shot, maps)
        result = pipeline.solve(frame, heatmaps=maps)
        np.testing.assert_array_equal(result["joints"], joints[-1, r])
        fused.append(maps)
        crops.append(frame["crops"])
        truths.append(frame["ground_truth"])
    pckh = orpose.pckh(np.stack(fused), np.stack(crops), dataset.cameras, np.stack(truths),
                       dataset.skeleton)
    assert_tables_close(pckh, metrics["pckh"])


def test_same_view_fusion_options_are_read_as_in_configs(dataset_path):
    dataset = orpose.Dataset(dataset_path)
    frame = dataset[0]
    args = (frame["heatmaps"], dataset.cameras, frame["crops"], frame["imu_directions"])
    kwargs = dict(skeleton=dataset.skeleton, bone_lengths=dataset.bone_length_template,
                  type="orn_same_view", depth_samples=20)
    weak = orpose.fuse(*args, lambda_=0.9, **kwargs)
    strong = orpose.fuse(*args, **{"lambda": 0.1}, **kwargs)
    joint = dataset.skeleton.joint_index("lelb")
    change_weak = np.abs(weak[:, joint] - frame["heatmaps"][:, joint]).sum()
    change_strong = np.abs(strong[:, joint] - frame["heatmaps"][:, joint]).sum()
    assert 0 < change_weak < change_strong
    nose = dataset.skeleton.joint_index("nose")  # on no IMU limb: unchanged
    np.testing.assert_array_equal(weak[:, nose], frame["heatmaps"][:, nose])
    with pytest.raises(ValueError, match="depth_sample"):
        orpose.fuse(*args, skeleton=dataset.skeleton, bone_lengths=dataset.bone_length_template,
                    depth_sample=20)


def test_run_returns_the_metrics_the_cli_writes(dataset_path, demo_run, workdir):
    metrics = orpose.run(os.path.join(ROOT, "configs/experiments/demo.yaml"), ["fusion.type=none"],
                         data=dataset_path, out=workdir / "from_python")
    with open(demo_run / "metrics.json") as f:
        expected = json.load(f)
    for key in ("frames", "pipeline", "mpjpe_mm", "pa_mpjpe_mm", "pckh"):
        assert metrics[key] == expected[key], key  # two runs of the same config
    assert set(metrics["time_ms_per_frame"]) == set(expected["time_ms_per_frame"])
    _, joints, _, _ = predictions(demo_run)
    truth = np.stack([frame["ground_truth"] for frame in orpose.Dataset(dataset_path)])
    errors = orpose.pose_errors(joints[-1], truth, orpose.Skeleton.preset("totalcapture16"))
    assert errors["frames"] == len(truth)
    assert_tables_close(errors["mpjpe_mm"], expected["mpjpe_mm"])
    assert_tables_close(errors["pa_mpjpe_mm"], expected["pa_mpjpe_mm"])


def test_camera_projection_rays_and_undistortion(dataset_path):
    camera = orpose.Dataset(dataset_path).cameras[0]
    assert camera.distortion == "opencv"
    forward = camera.R.T @ np.array([0.1, -0.05, 1.0])
    points = np.stack([camera.T + 3000.0 * forward, camera.T - 3000.0 * forward])
    pixels, valid = camera.project(points)
    assert valid.tolist() == [True, False]
    assert np.isnan(pixels[1]).all()
    np.testing.assert_allclose(camera.undistort(pixels[:1]), [[0.1, -0.05]], atol=1e-9)
    np.testing.assert_allclose(camera.ray(pixels[:1])[0], forward / np.linalg.norm(forward),
                               atol=1e-9)
    # A distortion-free camera: the pinhole formula.
    pinhole = orpose.Camera.from_dict({**camera.to_dict(), "distortion": "none"})
    pixel, _ = pinhole.project(points[:1])
    np.testing.assert_allclose(pixel[0], [camera.fx * 0.1 + camera.cx,
                                          camera.fy * -0.05 + camera.cy], rtol=1e-12)
    with pytest.raises(ValueError, match="points: expected shape"):
        camera.project(np.zeros((4, 2)))
    with pytest.raises(ValueError):
        orpose.Camera.from_dict({**camera.to_dict(), "fx": -1.0})
    with pytest.raises(ValueError, match="fisheye"):
        orpose.Camera.from_dict({**camera.to_dict(), "distortion": "fisheye"})


def test_skeletons():
    skeleton = orpose.Skeleton.preset("totalcapture16")
    assert skeleton.num_joints == 16 and skeleton.joint_names[0] == "root"
    assert skeleton.parents[0] == -1 and skeleton.parents[2] == 1
    assert skeleton.imu_limb_names[0] == "rhip-rkne" and skeleton.imu_limbs.shape == (8, 2)
    assert skeleton.groups[1] == "hip"
    h36m = orpose.Skeleton.from_file(orpose.config_dir() + "/skeletons/h36m17.yaml")
    assert h36m.num_joints == 17
    with pytest.raises(FileNotFoundError, match="totalcapture16"):  # lists the known presets
        orpose.Skeleton.preset("totalcapture15")


def test_bad_input_raises_with_the_message(dataset_path):
    dataset = orpose.Dataset(dataset_path)
    frame = dataset[0]
    pipeline = orpose.Pipeline.for_dataset(DEMO_PIPELINE, dataset)
    with pytest.raises(ValueError, match=r"heatmaps: expected shape \[V, J, H, W\]"):
        pipeline.solve(frame, heatmaps=frame["heatmaps"][:3])
    bad = frame["heatmaps"].copy()
    bad[0, 0, 0, 0] = np.inf
    with pytest.raises(ValueError, match="finite"):
        pipeline.solve(frame, heatmaps=bad)
    with pytest.raises(TypeError, match="heatmaps: expected a numeric array"):
        pipeline.solve(frame, heatmaps=np.full((4, 16, 64, 64), "x"))
    with pytest.raises(ValueError, match="unit vector"):
        pipeline.solve(frame, imu_directions=2.0 * frame["imu_directions"])
    with pytest.raises(ValueError, match="invertible"):
        pipeline.solve(frame, crops=np.zeros((4, 2, 3)))
    with pytest.raises(ValueError, match=r"pipeline\[1\].type: unknown solver 'orpsn'"):
        orpose.Pipeline.for_dataset("[{type: triangulate}, {type: orpsn}]", dataset)
    with pytest.raises(ValueError, match="binz"):
        orpose.Pipeline.for_dataset([{"type": "orpsm", "binz": 16}], dataset)
    with pytest.raises(ValueError, match="sequence stages must come last"):
        orpose.Pipeline.for_dataset("[{type: triangulate}, {type: sequence_refine}, "
                                    "{type: orpsm}]", dataset)
    with pytest.raises(ValueError, match="bone_lengths: expected 15"):
        orpose.Pipeline(DEMO_PIPELINE, skeleton=dataset.skeleton, cameras=dataset.cameras,
                        bone_lengths=[300.0])
    with pytest.raises(FileNotFoundError, match="nowhere.h5"):
        orpose.Dataset("/nowhere.h5")
    with pytest.raises(FileNotFoundError, match=r"nowhere\.yaml: .*no such file"):
        orpose.run("/nowhere.yaml")


def test_a_frame_no_stage_answers_is_nan_with_the_reason(dataset_path):
    dataset = orpose.Dataset(dataset_path)
    frame = dataset[0]
    pipeline = orpose.Pipeline.for_dataset(DEMO_PIPELINE, dataset)
    result = pipeline.solve(frame, heatmaps=np.zeros_like(frame["heatmaps"]))
    assert not result["has_pose"] and np.isnan(result["joints"]).all()
    assert not result["stages"][0]["solved"] and result["stages"][0]["error"]


def test_solves_from_threads_equal_serial_solves(dataset_path):
    dataset = orpose.Dataset(dataset_path)
    frames = [dataset[k] for k in range(4)]
    pipeline = orpose.Pipeline.for_dataset(DEMO_PIPELINE, dataset)
    serial = [pipeline.solve(frame)["joints"] for frame in frames]
    threaded = [None] * len(frames)

    def solve(k):
        threaded[k] = pipeline.solve(frames[k])["joints"]

    threads = [threading.Thread(target=solve, args=(k,)) for k in range(len(frames))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for a, b in zip(serial, threaded):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("change", [
    {"heatmaps": np.zeros((4, 16, 64))},
    {"heatmaps": np.zeros((4, 16, 1, 1))},
    {"heatmaps": [[1.0, 2.0]]},
    {"heatmaps": "heatmaps"},
    {"crops": np.zeros((4, 3, 2))},
    {"crops": np.full((4, 2, 3), np.nan)},
    {"imu_directions": np.zeros((7, 3))},
    {"imu_directions": np.array([[np.nan, 0.0, 1.0]] * 8)},
    {"ground_truth": np.zeros((16, 2))},
    {"ground_truth": np.full((16, 3), np.nan)},
])
def test_malformed_frames_raise_never_crash(dataset_path, change):
    dataset = orpose.Dataset(dataset_path)
    pipeline = orpose.Pipeline.for_dataset(DEMO_PIPELINE, dataset)
    with pytest.raises((ValueError, TypeError)):
        pipeline.solve(dataset[0], **change)
    fuser = orpose.Fuser(dataset.skeleton, dataset.bone_length_template,
                         {"type": "orn_same_view", "depth_samples": 2})
    frame = {**dataset[0], **change}
    if "ground_truth" not in change:
        with pytest.raises((ValueError, TypeError)):
            fuser(frame["heatmaps"], dataset.cameras, frame["crops"], frame["imu_directions"])


def test_cmake_install_gives_an_importable_package(workdir):
    prefix = workdir / "prefix"
    subprocess.run(["cmake", "--install", BUILD, "--prefix", str(prefix)], check=True,
                   capture_output=True)
    site = next(prefix.glob("lib/python3*/site-packages"))
    completed = subprocess.run(
        ["/usr/bin/python3", "-c", "import orpose, orpose.compat; print(orpose.__file__)"],
        capture_output=True, text=True, cwd=str(workdir),
        env={**os.environ, "PYTHONPATH": str(site)})
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.startswith(str(site))


def test_the_gil_is_released_while_cpp_runs(dataset_path):
    dataset = orpose.Dataset(dataset_path)
    frame = dataset[0]
    fuser = orpose.Fuser(dataset.skeleton, dataset.bone_length_template,
                         {"type": "orn_cross_view"})
    span = []

    def fuse():
        start = time.perf_counter()
        fuser(frame["heatmaps"], dataset.cameras, frame["crops"], frame["imu_directions"])
        span.extend([start, time.perf_counter()])

    worker = threading.Thread(target=fuse)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    during = sum(span[0] < t < span[1] for t in ticks)
    assert during > 100, f"{during} Python steps ran during the {span[1] - span[0]:.3f} s fusion"


def test_bone_lengths_given_per_solve_replace_the_template(dataset_path):
    dataset = orpose.Dataset(dataset_path)
    frame = dataset[5]
    template = np.asarray(dataset.bone_length_template)
    pipeline = orpose.Pipeline.for_dataset("[{type: orpsm}]", dataset)
    default = pipeline.solve(frame)["joints"]
    np.testing.assert_array_equal(pipeline.solve(frame, bone_lengths=template)["joints"], default)
    longer = pipeline.solve(frame, bone_lengths=1.3 * template)["joints"]
    assert not np.array_equal(longer, default)
    np.testing.assert_array_equal(pipeline.solve(frame)["joints"], default)  # not kept
    with pytest.raises(ValueError, match="bone_lengths: expected finite positive"):
        pipeline.solve(frame, bone_lengths=-template)
