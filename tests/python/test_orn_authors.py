"""orpose's ORN against an independent numpy transcription of the authors' equations
(CHUNYUWANG/imu-human-pose-pytorch, lib/models/orn.py, CamFusionModule.forward), on small
random heatmaps and pinhole cameras. PyTorch is not available here, so what is compared is
this transcription, not their code run:

  - every heatmap pixel (x, y) of view u back-projected through inv(affine), inv(K) and
    scaled to each depth of logspace(2.7, 3.9, 100) (z-depth in camera u), moved to the world
    (R_uᵀ p + T_u, T the camera centre), offset by ∓ the bone vector (child from parent: −,
    parent from child: +), projected into view v (R_v (Q − T_v), divided by z, K_v, affine_v);
  - grid_sample with align_corners=True and zeros padding: bilinear (each of the four
    corners outside the map counts 0) or nearest (nearbyint: ties to even, 0 outside);
  - max over depths; in-view fusion uses v = u, cross-view the mean over all views (the
    roll over offsets 0..V−1); the sum over a joint's terms divided by 2 for the joints on two
    IMU limbs (imu_bone_norm_factor).

Their output is the fused term alone; orpose's with lambda 0 is that term (for the joints with
an IMU limb). Run as a script to print the differences.
"""

import numpy as np
import pytest

import orpose

DEPTHS = 10.0 ** np.linspace(2.7, 3.9, 100)  # torch.logspace(2.7, 3.9, 100)


def sample(heatmap, x, y, mode):
    """grid_sample(align_corners=True, padding_mode='zeros') at unnormalised (x, y)."""
    h, w = heatmap.shape
    if mode == "nearest":
        ix, iy = np.rint(x).astype(np.int64), np.rint(y).astype(np.int64)  # half to even
        inside = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        return np.where(inside, heatmap[np.clip(iy, 0, h - 1), np.clip(ix, 0, w - 1)], 0.0)
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = x - x0, y - y0
    total = np.zeros_like(x)
    for dx, dy, weight in ((0, 0, (1 - fx) * (1 - fy)), (1, 0, fx * (1 - fy)),
                           (0, 1, (1 - fx) * fy), (1, 1, fx * fy)):
        cx, cy = x0 + dx, y0 + dy
        inside = (cx >= 0) & (cx < w) & (cy >= 0) & (cy < h)
        total += np.where(inside, heatmap[np.clip(cy, 0, h - 1), np.clip(cx, 0, w - 1)], 0.0) * weight
    return total


def authors_orn(heatmaps, cams, affines, terms, cross_view, mode):
    """The fused term per view and joint ([V, J, H, W], NaN where a joint has no term);
    cams: (K, R, T); affines: 3×3 heatmap_from_image; terms: (target, source, offset)."""
    views, joints, h, w = heatmaps.shape
    ys, xs = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    uv1 = np.stack([xs.ravel(), ys.ravel(), np.ones(h * w)]).astype(np.float64)
    fused = np.zeros((views, joints, h * w))
    count = np.zeros(joints)
    for target, _, _ in terms:
        count[target] += 1
    min_depth = np.inf
    for u in range(views):
        k_u, r_u, t_u = cams[u]
        rays = np.linalg.inv(k_u) @ np.linalg.inv(affines[u]) @ uv1  # z = 1
        points = r_u.T @ (rays[:, None, :] * DEPTHS[None, :, None]).reshape(3, -1) + t_u[:, None]
        for target, source, offset in terms:
            q = points + offset[:, None]
            targets = range(views) if cross_view else [u]
            total = np.zeros(h * w)
            for v in targets:
                k_v, r_v, t_v = cams[v]
                cam = r_v @ (q - t_v[:, None])
                min_depth = min(min_depth, cam[2].min())
                hm = affines[v] @ k_v @ (cam / cam[2:3])
                values = sample(heatmaps[v, source], hm[0], hm[1], mode)
                total += values.reshape(len(DEPTHS), h * w).max(axis=0)
            fused[u, target] += total / len(targets)
    with np.errstate(invalid="ignore"):
        fused = fused / count[None, :, None]
    fused[:, count == 0] = np.nan
    return fused.reshape(views, joints, h, w), min_depth


def scene(seed, size=24, views=3, smooth=True):
    """Pinhole cameras on a ring around (0, 0, 1000) mm, square crops, heatmaps of random
    Gaussian blobs (smooth) or uniform noise, random unit IMU directions and limb lengths."""
    rng = np.random.default_rng(seed)
    skeleton = orpose.Skeleton.preset("totalcapture16")
    cameras, cams, crops, affines = [], [], [], []
    for v in range(views):
        angle = 2 * np.pi * v / views + 0.3
        centre = np.array([6000 * np.cos(angle), 6000 * np.sin(angle), 1500.0])
        forward = np.array([0.0, 0.0, 1000.0]) - centre
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        down = np.cross(forward, right)
        r = np.stack([right, down, forward])
        fx, cx, cy = 1600.0 + 40 * v, 500.0 + 3 * v, 480.0
        cameras.append(orpose.Camera(R=r, T=centre, fx=fx, fy=fx * 1.01, cx=cx, cy=cy,
                                     width=1000, height=1000))
        cams.append((np.array([[fx, 0, cx], [0, fx * 1.01, cy], [0, 0, 1]]), r, centre))
        left, top, side = 250.0 + 10 * v, 200.0 - 5 * v, 500.0 + 20 * v
        scale = size / side
        crop = np.array([[scale, 0, -left * scale - 0.5], [0, scale, -top * scale - 0.5]])
        crops.append(crop)
        affines.append(np.vstack([crop, [0, 0, 1]]))
    joints = skeleton.num_joints
    if smooth:
        heatmaps = np.zeros((views, joints, size, size))
        ys, xs = np.mgrid[0:size, 0:size]
        for v in range(views):
            for j in range(joints):
                for _ in range(2):
                    bx, by = rng.uniform(2, size - 3, 2)
                    heatmaps[v, j] += rng.uniform(0.3, 1.0) * np.exp(
                        -((xs - bx) ** 2 + (ys - by) ** 2) / (2 * 2.0 ** 2))
    else:
        heatmaps = rng.uniform(0, 1, (views, joints, size, size))
    heatmaps = heatmaps.astype(np.float32)
    directions = rng.normal(size=(skeleton.num_imu_limbs, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    bone_lengths = rng.uniform(250, 450, skeleton.num_bones)
    bones = [tuple(b) for b in np.asarray(skeleton.bones).tolist()]
    terms = []
    for b, (parent, child) in enumerate(np.asarray(skeleton.imu_limbs).tolist()):
        vector = directions[b] * bone_lengths[bones.index((parent, child))]
        terms.append((child, parent, -vector))
        terms.append((parent, child, vector))
    return dict(skeleton=skeleton, cameras=cameras, cams=cams, crops=np.array(crops),
                affines=affines, heatmaps=heatmaps, directions=directions,
                bone_lengths=bone_lengths, terms=terms)


def compare(seed, cross_view, mode, smooth=True):
    """Largest |orpose − authors| over the joints with an IMU limb, the share of values within
    5e-6, and the smallest z of any projected sample (all in front of the cameras)."""
    s = scene(seed, smooth=smooth)
    kind = "orn_cross_view" if cross_view else "orn_same_view"
    ours = orpose.fuse(s["heatmaps"], s["cameras"], s["crops"], s["directions"],
                       skeleton=s["skeleton"], bone_lengths=s["bone_lengths"], type=kind,
                       lambda_=0.0, depths="authors", sampling=mode)
    theirs, min_depth = authors_orn(s["heatmaps"].astype(np.float64), s["cams"], s["affines"],
                                    s["terms"], cross_view, mode)
    fused = ~np.isnan(theirs)
    difference = np.abs(ours.astype(np.float64)[fused] - theirs[fused])
    return difference.max(), np.mean(difference <= 5e-6), min_depth


@pytest.mark.parametrize("cross_view", [False, True])
def test_bilinear_equals_the_authors_equations(cross_view):
    largest, within, min_depth = compare(1, cross_view, "bilinear")
    assert min_depth > 1.0  # no sample behind a camera (orpose counts those as 0, they do not)
    assert largest <= 5e-6, largest


@pytest.mark.parametrize("cross_view", [False, True])
def test_nearest_equals_the_authors_equations_but_at_float_ties(cross_view):
    # orpose projects in float, the transcription in double: a sample within float error of a
    # pixel edge may round to the neighbour; nearly all values agree.
    largest, within, _ = compare(2, cross_view, "nearest")
    assert within >= 0.999, (within, largest)


if __name__ == "__main__":
    for smooth in (True, False):
        for mode in ("bilinear", "nearest"):
            for cross_view in (False, True):
                largest, within, min_depth = compare(1, cross_view, mode, smooth)
                print(f"{'blobs' if smooth else 'uniform noise':13s} {mode:8s} "
                      f"{'cross' if cross_view else 'same '}-view: max |diff| {largest:.2e}, "
                      f"{100 * within:.3f} % within 5e-6, min z {min_depth:.0f} mm")
