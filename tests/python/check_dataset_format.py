#!/usr/bin/python3
"""Checks that orpose HDF5 files have exactly the layout docs/dataset_format.md documents.

Uses only h5py and numpy (Debian: python3-h5py), never orpose's own code, so that it reads
the files as a researcher would.

  check_dataset_format.py --dataset D.h5 [--predictions P.h5] [--pattern]
      [--projection V,F,J,U,Vpx ...]

--pattern additionally checks the values written by tests/io/dataset_python_test.cc
(formulas repeated below). --projection checks that the documented camera model maps the
ground truth joint J of frame F into camera V at pixel (U, Vpx), as orpose's Camera does.
Exit status 0 when every check passes; otherwise the failed checks are printed.
"""

import argparse
import math
import sys

import h5py
import numpy as np

FAILURES = []


def check(condition, message):
    if not condition:
        FAILURES.append(message)
    return condition


def expect_dataset(f, path, dtype, shape):
    """The dataset exists with this dtype (numpy) and shape (None = any size)."""
    if not check(path in f, f"{path}: missing"):
        return None
    d = f[path]
    if not check(isinstance(d, h5py.Dataset), f"{path}: not a dataset"):
        return None
    check(len(d.shape) == len(shape) and
          all(s is None or s == n for s, n in zip(shape, d.shape)),
          f"{path}: shape {d.shape}, documented {shape}")
    if dtype == "str":
        check(h5py.check_string_dtype(d.dtype) is not None,
              f"{path}: dtype {d.dtype}, documented variable-length string")
        check(h5py.check_string_dtype(d.dtype) is not None and
              h5py.check_string_dtype(d.dtype).length is None,
              f"{path}: strings are not variable-length")
    else:
        check(d.dtype == np.dtype(dtype), f"{path}: dtype {d.dtype}, documented {dtype}")
    return d


def expect_string_attribute(obj, name, where):
    if not check(name in obj.attrs, f"{where}: attribute {name} missing"):
        return None
    value = obj.attrs[name]
    check(isinstance(value, str), f"{where}: attribute {name} is {type(value)}, documented str")
    return value


def all_paths(f):
    paths = []
    f.visit(lambda name: paths.append("/" + name))
    return set(paths)


DATASET_PATHS = {
    "/skeleton", "/skeleton/joint_names", "/skeleton/imu_limb_names",
    "/skeleton/bone_length_template_mm",
    "/cameras", "/cameras/names", "/cameras/cam_from_world", "/cameras/center_in_world_mm",
    "/cameras/intrinsics", "/cameras/image_size", "/cameras/distortion_model",
    "/cameras/distortion_coefficients",
    "/frames", "/frames/heatmaps", "/frames/heatmap_from_image", "/frames/imu_directions",
    "/frames/ground_truth_mm", "/frames/sequence_id", "/frames/subject_id",
    "/frames/action_id", "/frames/frame_in_sequence",
    "/labels", "/labels/sequences", "/labels/subjects", "/labels/actions",
}

PREDICTION_PATHS = {
    "/joint_names", "/stage_names", "/joints_mm", "/confidence", "/ground_truth_mm",
    "/frames", "/frames/frame_index", "/frames/sequence_id", "/frames/subject_id",
    "/frames/action_id", "/frames/frame_in_sequence",
    "/labels", "/labels/sequences", "/labels/subjects", "/labels/actions",
}


def check_labels(f, frames):
    for kind, table in (("sequence", "sequences"), ("subject", "subjects"),
                        ("action", "actions")):
        names = expect_dataset(f, f"/labels/{table}", "str", (None,))
        ids = expect_dataset(f, f"/frames/{kind}_id", "int32", (frames,))
        if names is not None and ids is not None and frames > 0:
            check(ids[()].min() >= 0 and ids[()].max() < names.shape[0],
                  f"/frames/{kind}_id: indices outside /labels/{table}")
    expect_dataset(f, "/frames/frame_in_sequence", "int64", (frames,))


def project(R, T, fx, fy, cx, cy, model, k, X):
    """docs/dataset_format.md, "Camera model"."""
    k1, k2, k3, p1, p2 = k
    p = R @ (X - T)
    x, y = p[0] / p[2], p[1] / p[2]
    r2 = x * x + y * y
    radial = 1 + k1 * r2 + k2 * r2 ** 2 + k3 * r2 ** 3
    if model == "none":
        xd, yd = x, y
    elif model == "opencv":
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    elif model == "h36m":
        t = p1 * y + p2 * x
        xd = x * (radial + t) + p2 * r2
        yd = y * (radial + t) + p1 * r2
    else:
        raise ValueError(model)
    return np.array([fx * xd + cx, fy * yd + cy])


# ----- The values tests/io/dataset_python_test.cc writes (keep both in step).

def pattern_heatmap(f, v, j, y, x):
    return np.float32(((f * 7 + v * 5 + j * 3 + y * 2 + x) % 97) / 97.0)


def pattern_affine(f, v):
    return np.array([[1.0 + f, 0.5, 10.0 * v], [0.25, 2.0 + v, -3.0]])


def pattern_imu(f, b):
    if (f + b) % 2 == 0:
        return np.full(3, np.nan)
    return np.eye(3)[b % 3]


def pattern_ground_truth(f, j):
    return np.array([100.0 * j, 50.0 * f, 3000.0 + 10.0 * j])


def check_dataset(path, pattern, projections):
    with h5py.File(path, "r") as f:
        extra = all_paths(f) - DATASET_PATHS
        check(not extra, f"{path}: undocumented objects {sorted(extra)}")
        if not check(expect_string_attribute(f, "format", "/") == "orpose-dataset",
                     f"{path}: root attribute format is not 'orpose-dataset'"):
            return
        check("format_version" in f.attrs and f.attrs["format_version"] == 1 and
              f.attrs["format_version"].dtype == np.int32, "/: format_version is not int32 1")
        expect_string_attribute(f, "generator_config", "/")
        skeleton_name = expect_string_attribute(f["skeleton"], "name", "/skeleton")

        joints = expect_dataset(f, "/skeleton/joint_names", "str", (None,))
        limbs = expect_dataset(f, "/skeleton/imu_limb_names", "str", (None,))
        J, B = joints.shape[0], limbs.shape[0]
        if "/skeleton/bone_length_template_mm" in f:
            expect_dataset(f, "/skeleton/bone_length_template_mm", "float64", (J - 1,))

        names = expect_dataset(f, "/cameras/names", "str", (None,))
        V = names.shape[0]
        R = expect_dataset(f, "/cameras/cam_from_world", "float64", (V, 3, 3))
        T = expect_dataset(f, "/cameras/center_in_world_mm", "float64", (V, 3))
        K = expect_dataset(f, "/cameras/intrinsics", "float64", (V, 4))
        size = expect_dataset(f, "/cameras/image_size", "int32", (V, 2))
        models = expect_dataset(f, "/cameras/distortion_model", "str", (V,))
        k = expect_dataset(f, "/cameras/distortion_coefficients", "float64", (V, 5))
        model_names = list(models.asstr()[()])
        check(set(model_names) <= {"none", "opencv", "h36m"},
              f"/cameras/distortion_model: {model_names}")
        for v in range(V):
            check(np.allclose(R[v] @ R[v].T, np.eye(3)) and np.linalg.det(R[v]) > 0,
                  f"/cameras/cam_from_world[{v}]: not a rotation")

        heatmaps = expect_dataset(f, "/frames/heatmaps", "float32", (None, V, J, None, None))
        F, H, W = heatmaps.shape[0], heatmaps.shape[3], heatmaps.shape[4]
        check(heatmaps.chunks == (1, V, J, H, W),
              f"/frames/heatmaps: chunks {heatmaps.chunks}, documented one frame per chunk")
        check(heatmaps.compression == "gzip" and not heatmaps.shuffle and heatmaps.fletcher32,
              f"/frames/heatmaps: compression {heatmaps.compression}, shuffle "
              f"{heatmaps.shuffle}, fletcher32 {heatmaps.fletcher32}; documented gzip (deflate) "
              "without shuffle, with the Fletcher32 checksum")
        affines = expect_dataset(f, "/frames/heatmap_from_image", "float64", (F, V, 2, 3))
        imu = expect_dataset(f, "/frames/imu_directions", "float64", (F, B, 3))
        truth = None
        if "/frames/ground_truth_mm" in f:
            truth = expect_dataset(f, "/frames/ground_truth_mm", "float64", (F, J, 3))
        check_labels(f, F)

        if F > 0 and B > 0:
            d = imu[()]
            missing = np.isnan(d).all(axis=2)
            check(np.array_equal(missing, np.isnan(d).any(axis=2)),
                  "/frames/imu_directions: a direction is partly NaN")
            norms = np.linalg.norm(d[~missing], axis=1)
            check(np.allclose(norms, 1.0, atol=1e-4), "/frames/imu_directions: not unit")

        if pattern:
            check(skeleton_name == "pattern3", f"/skeleton name {skeleton_name}")
            check(list(joints.asstr()[()]) == ["root", "hip", "knee"], "/skeleton/joint_names")
            check(list(limbs.asstr()[()]) == ["root-hip", "hip-knee"], "/skeleton/imu_limb_names")
            check(list(names.asstr()[()]) == ["cam0", "cam1"], "/cameras/names")
            check(model_names == ["opencv", "h36m"], "/cameras/distortion_model")
            check(np.array_equal(f["/skeleton/bone_length_template_mm"][()], [100.0, 200.0]),
                  "/skeleton/bone_length_template_mm")
            check(np.array_equal(R[1], [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]),
                  "/cameras/cam_from_world[1] is not stored row-major")
            check(np.array_equal(T[()], [[0, -50, -2000], [100, -50, -2000]]),
                  "/cameras/center_in_world_mm")
            check(np.array_equal(K[1], [1001, 1002, 500, 400]), "/cameras/intrinsics order")
            check(np.array_equal(size[1], [1000, 801]), "/cameras/image_size order")
            check(np.array_equal(k[1], [0.02, 0.02, 0.03, 0.004, 0.005]),
                  "/cameras/distortion_coefficients order")
            hm = heatmaps[1]  # one frame: what a streaming reader does
            for v in range(V):
                for j in range(J):
                    for y in range(H):
                        for x in range(W):
                            if hm[v, j, y, x] != pattern_heatmap(1, v, j, y, x):
                                check(False, f"/frames/heatmaps[1,{v},{j},{y},{x}] = "
                                      f"{hm[v, j, y, x]}, expected axis order [F,V,J,H,W]")
            for fr in range(F):
                for v in range(V):
                    check(np.array_equal(affines[fr, v], pattern_affine(fr, v)),
                          f"/frames/heatmap_from_image[{fr},{v}]")
                for b in range(B):
                    check(np.array_equal(imu[fr, b], pattern_imu(fr, b), equal_nan=True),
                          f"/frames/imu_directions[{fr},{b}]")
                for j in range(J):
                    check(np.array_equal(truth[fr, j], pattern_ground_truth(fr, j)),
                          f"/frames/ground_truth_mm[{fr},{j}]")
            seq = f["/labels/sequences"].asstr()[()]
            act = f["/labels/actions"].asstr()[()]
            sub = f["/labels/subjects"].asstr()[()]
            for fr in range(F):
                check(seq[f["/frames/sequence_id"][fr]] == f"seq{fr // 2}", f"sequence of {fr}")
                check(act[f["/frames/action_id"][fr]] == ("walk" if fr < 2 else "run"),
                      f"action of {fr}")
                check(sub[f["/frames/subject_id"][fr]] == "S1", f"subject of {fr}")
                check(f["/frames/frame_in_sequence"][fr] == fr % 2, f"frame_in_sequence {fr}")

        for spec in projections:
            v, fr, j, u, vpx = spec.split(",")
            v, fr, j = int(v), int(fr), int(j)
            pixel = project(R[v], T[v], *K[v], model_names[v], k[v], truth[fr, j])
            check(np.allclose(pixel, [float(u), float(vpx)], atol=1e-6),
                  f"camera {v}: documented model gives {pixel}, orpose gives ({u}, {vpx})")


def check_predictions(path, pattern):
    with h5py.File(path, "r") as f:
        extra = all_paths(f) - PREDICTION_PATHS
        check(not extra, f"{path}: undocumented objects {sorted(extra)}")
        if not check(expect_string_attribute(f, "format", "/") == "orpose-predictions",
                     f"{path}: root attribute format is not 'orpose-predictions'"):
            return
        check("format_version" in f.attrs and f.attrs["format_version"] == 1 and
              f.attrs["format_version"].dtype == np.int32, "/: format_version is not int32 1")
        dataset = expect_string_attribute(f, "dataset", "/")
        joints = expect_dataset(f, "/joint_names", "str", (None,))
        stages = expect_dataset(f, "/stage_names", "str", (None,))
        J, S = joints.shape[0], stages.shape[0]
        index = expect_dataset(f, "/frames/frame_index", "int64", (None,))
        F = index.shape[0]
        joints_mm = expect_dataset(f, "/joints_mm", "float64", (S, F, J, 3))
        confidence = expect_dataset(f, "/confidence", "float64", (S, F, J))
        truth = None
        if "/ground_truth_mm" in f:
            truth = expect_dataset(f, "/ground_truth_mm", "float64", (F, J, 3))
        check_labels(f, F)
        if pattern:
            check(dataset == "pattern.h5", f"/ dataset attribute {dataset}")
            check(list(stages.asstr()[()]) == ["triangulate", "orpsm"], "/stage_names")
            check(np.array_equal(index[()], np.arange(F) + 10), "/frames/frame_index")
            for s in range(S):
                for fr in range(F):
                    if s == 1 and fr == 0:
                        check(np.isnan(joints_mm[s, fr]).all() and
                              np.isnan(confidence[s, fr]).all(), "unset entry is not NaN")
                        continue
                    for j in range(J):
                        check(np.array_equal(joints_mm[s, fr, j], [1000.0 * s + fr, j, -j]),
                              f"/joints_mm[{s},{fr},{j}]")
                        check(confidence[s, fr, j] == 0.5 * s + 0.01 * j,
                              f"/confidence[{s},{fr},{j}]")
            for fr in range(F):
                for j in range(J):
                    check(np.array_equal(truth[fr, j], pattern_ground_truth(fr, j)),
                          f"/ground_truth_mm[{fr},{j}]")


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--dataset", required=True)
    parser.add_argument("--predictions")
    parser.add_argument("--pattern", action="store_true")
    parser.add_argument("--projection", action="append", default=[])
    args = parser.parse_args()
    check_dataset(args.dataset, args.pattern, args.projection)
    if args.predictions:
        check_predictions(args.predictions, args.pattern)
    for failure in FAILURES:
        print("FAIL:", failure)
    if not FAILURES:
        print("check_dataset_format: all checks passed")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
