#!/usr/bin/python3
"""Figures of one `orpose run` (called by `orpose plot`; Debian's python3 + h5py + matplotlib).

  plot_run.py RUN_DIR OUT_DIR FRAME CONFIG_DIR

writes into OUT_DIR:
  errors_per_joint.png  mean error per joint, one bar per pipeline stage (needs ground truth)
  error_over_time.png   per stage the mean joint error of every frame (needs ground truth)
  skeleton_frame<N>.png the last stage's pose of row N against the ground truth, in 3D
  crops_frame<N>.png    per view row N's heatmaps (max over joints, the crop as the heatmap sees
                        it) with the last stage's joints and the ground truth projected into it
                        (needs the run's dataset and the orpose module on PYTHONPATH)
"""
import argparse
import os
import subprocess
import sys

import h5py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import yaml


def strings(dataset):
    return [s.decode() if isinstance(s, bytes) else s for s in dataset[()]]


def parents_of(config_dir, joint_names):
    """The parent indices of the preset in CONFIG_DIR/skeletons with these joints."""
    folder = os.path.join(config_dir, "skeletons")
    for file in sorted(os.listdir(folder)):
        with open(os.path.join(folder, file)) as stream:
            skeleton = yaml.safe_load(stream)
        parent = {j["name"]: j.get("parent") for j in skeleton["joints"]}
        if list(parent) == joint_names:
            return skeleton["name"], [joint_names.index(parent[n]) if parent[n] else -1
                                      for n in joint_names]
    sys.exit(f"plot_run.py: no skeleton in {folder} has the joints {joint_names}")


def draw_bones(ax, points, parents, *style, label=None, **line):
    """A line from each joint to its parent; `label` on the first bone only (one legend entry)."""
    for j, p in enumerate(parents):
        if p >= 0:
            ax.plot(*zip(points[p], points[j]), *style, label=label if j == 1 else None, **line)


def save_error_figure(fig, ax, title, path):
    """Labels an error figure (y in mm, legend of the stages), writes it to `path`, returns it."""
    ax.set_ylabel("mean joint error (mm)")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_crops(dataset, row, pose, stage, truth, parents, path):
    """Per view the max over joints of the row's heatmaps, the pose and truth drawn in it."""
    if not dataset or not os.path.exists(dataset) or row < 0:
        print(f"orpose plot: skipped {path}: the run's dataset '{dataset}' (row {row}) "
              "is not found")
        return None
    # Probe in a child: a module built with the sanitizers aborts an uninstrumented python.
    if subprocess.run([sys.executable, "-c", "import orpose"], capture_output=True).returncode:
        print(f"orpose plot: skipped {path}: the orpose module does not import (PYTHONPATH)")
        return None
    import orpose
    data = orpose.Dataset(dataset)
    frame = data[row]
    cameras = data.rigs[frame["rig"]]
    fig, axes = plt.subplots(1, len(cameras), figsize=(3.2 * len(cameras), 3.6), squeeze=False)
    for v, (ax, camera) in enumerate(zip(axes[0], cameras)):
        ax.imshow(frame["heatmaps"][v].max(axis=0), cmap="gray")  # pixel centres at integers
        for points, label, color in ((pose, stage, "tab:blue"), (truth, "ground truth", "tab:red")):
            if points is None:
                continue
            finite = np.isfinite(points).all(axis=1)  # NaN joints: no result / not set
            pixels, valid = camera.project(np.where(finite[:, None], points, 0.0))
            crop = frame["crops"][v]  # image pixel (u, v) → heatmap pixel A · (u, v, 1)
            hm = np.where((valid & finite)[:, None], pixels @ crop[:, :2].T + crop[:, 2], np.nan)
            draw_bones(ax, hm, parents, color=color, linewidth=1)
            ax.scatter(*hm.T, color=color, s=10, label=label)
        ax.set_title(camera.name or f"view {v}")
        ax.axis("off")
    axes[0][0].legend(loc="lower left", fontsize=7)
    rendered = frame["heatmaps_from_keypoints"]
    source = "heatmaps rendered from the keypoints" if rendered else "heatmaps"
    fig.suptitle(f"dataset frame {row}: {source}, max over joints")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                     epilog=__doc__.split("\n", 3)[3],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", help="the run's output folder (holding predictions.h5)")
    parser.add_argument("out_dir", help="the folder the PNGs are written into")
    parser.add_argument("frame", type=int, help="the row of the run to draw in 3D and in the crops")
    parser.add_argument("config_dir", help="the configs/ folder (its skeletons/ name the bones)")
    args = parser.parse_args()
    run_dir, out_dir, frame, config_dir = args.run_dir, args.out_dir, args.frame, args.config_dir
    os.makedirs(out_dir, exist_ok=True)
    with h5py.File(os.path.join(run_dir, "predictions.h5"), "r") as f:
        joints = f["/joints_mm"][()]  # [S, F, J, 3]
        stages = strings(f["/stage_names"])
        names = strings(f["/joint_names"])
        truth = f["/ground_truth_mm"][()] if "/ground_truth_mm" in f else None
        dataset = f.attrs["dataset"]
        dataset = dataset.decode() if isinstance(dataset, bytes) else str(dataset)
        rows = f["/frames/frame_index"][()]  # each row's frame in the dataset
    if not 0 <= frame < joints.shape[1]:
        sys.exit(f"plot_run.py: --frame {frame} outside [0, {joints.shape[1]})")
    written = []
    if truth is not None:
        errors = np.linalg.norm(joints - truth[None], axis=3)  # [S, F, J]
        per_joint = np.nanmean(errors, axis=1)
        width = 0.8 / len(stages)
        fig, ax = plt.subplots(figsize=(max(8, 0.6 * len(names)), 4))
        for s, stage in enumerate(stages):
            ax.bar(np.arange(len(names)) + (s - (len(stages) - 1) / 2) * width, per_joint[s],
                   width, label=f"{stage} ({np.nanmean(errors[s]):.1f} mm)")
        ax.set_xticks(np.arange(len(names)), names, rotation=45)
        written.append(save_error_figure(fig, ax, "Error per joint and stage",
                                         os.path.join(out_dir, "errors_per_joint.png")))

        fig, ax = plt.subplots(figsize=(9, 4))
        for s, stage in enumerate(stages):
            ax.plot(np.nanmean(errors[s], axis=1), label=stage, linewidth=1)
        ax.set_xlabel("row (frame of the run)")
        written.append(save_error_figure(fig, ax, "Error over time",
                                         os.path.join(out_dir, "error_over_time.png")))

    skeleton, parents = parents_of(config_dir, names)
    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    poses = [(joints[-1, frame], f"{stages[-1]}", "tab:blue", "-")]
    if truth is not None:
        poses.append((truth[frame], "ground truth", "tab:red", "--"))
    for pose, label, color, style in poses:
        draw_bones(ax, pose, parents, style, color=color, label=label)
        ax.scatter(*pose.T, color=color, s=8)
    center = np.nanmean(poses[0][0], axis=0)
    for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), center):
        set_lim(c - 1000, c + 1000)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_title(f"{skeleton}, row {frame}")
    ax.legend()
    written.append(os.path.join(out_dir, f"skeleton_frame{frame}.png"))
    fig.savefig(written[-1], dpi=100)
    plt.close(fig)
    crops = plot_crops(dataset, int(rows[frame]), joints[-1, frame], stages[-1],
                       None if truth is None else truth[frame], parents,
                       os.path.join(out_dir, f"crops_frame{frame}.png"))
    written += [crops] if crops else []
    for path in written:
        print(f"orpose plot: wrote {path}")


if __name__ == "__main__":
    main()
