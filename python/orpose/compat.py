"""The authors' interface (CHUNYUWANG/imu-human-pose-pytorch) on the orpose C++ core.

`rpsm(...)` takes the arguments of the reference's `multiviews.pictorial.rpsm` and returns
what it returns (the pose [J, 3], mm); `CamFusion` takes the tensors of the reference's
`models.orn.CamFusionModule.forward` and returns the heatmaps its `MultiViewPose.forward`
outputs. Torch tensors are read through numpy (`.detach().cpu().numpy()`); this module does
not import torch. Differences from the reference are listed in docs/python.md (joint order
of the skeleton preset, fx/fy kept apart, bilinear sampling in ORN unless
`CamFusion(..., sampling="nearest")`, the pairwise terms
computed here from the limb lengths and tolerance rather than passed in).
"""

import functools

import numpy as np

import orpose

_preset = functools.lru_cache(maxsize=None)(orpose.Skeleton.preset)  # reads a YAML file

# The reference's PICT_STRUCT defaults (its experiments' configs).
_DEFAULTS = {"FIRST_NBINS": 16, "RECUR_NBINS": 2, "RECUR_DEPTH": 10, "GRID_SIZE": 2000.0,
             "LIMB_LENGTH_TOLERANCE": 150.0}


def _numpy(value, dtype=np.float64):
    if hasattr(value, "detach"):  # a torch tensor
        value = value.detach().cpu().numpy()
    return np.asarray(value, dtype=dtype)


def _get(config, section, key, default):
    """config.SECTION.KEY of the reference's easydict config (or a dict), else `default`."""
    if config is None:
        return default
    part = config[section] if isinstance(config, dict) else getattr(config, section, None)
    if part is None:
        return default
    value = part.get(key) if isinstance(part, dict) else getattr(part, key, None)
    return default if value is None else value


def camera_from_reference(cam, distortion="h36m"):
    """An orpose.Camera from the reference's camera dict (R, T [3, 1] mm, fx, fy, cx, cy, k
    [3, 1], p [2, 1]; Human3.6M / Total Capture convention x_cam = R (X − T)), with the
    Human3.6M distortion model unless the dict says `distortion`. The image size is the
    dict's width/height when present, else 2 cx × 2 cy."""
    cx, cy = float(_numpy(cam["cx"])), float(_numpy(cam["cy"]))
    return orpose.Camera(
        _numpy(cam["R"]).reshape(3, 3), _numpy(cam["T"]).reshape(3),
        float(_numpy(cam["fx"])), float(_numpy(cam["fy"])), cx, cy,
        int(cam.get("width", round(2 * cx))), int(cam.get("height", round(2 * cy))),
        distortion=cam.get("distortion", distortion),
        k=list(_numpy(cam.get("k", np.zeros(3))).reshape(3)),
        p=list(_numpy(cam.get("p", np.zeros(2))).reshape(2)), name=str(cam.get("name", "")))


def crop_from_box(center, scale, image_size, heatmap_size):
    """heatmap_from_image [2, 3] of a SimpleBaseline box: the reference's
    get_affine_transform(center, scale, 0, image_size) (a similarity taking the box of width
    200·scale[0] around `center` to the network input) followed by the input → heatmap
    scaling heatmap_size / image_size. Sizes are (width, height)."""
    center = _numpy(center).reshape(2)
    s = float(image_size[0]) / (200.0 * float(_numpy(scale).reshape(-1)[0]))
    sx = s * float(heatmap_size[0]) / float(image_size[0])
    sy = s * float(heatmap_size[1]) / float(image_size[1])
    return np.array([[sx, 0.0, 0.5 * heatmap_size[0] - sx * center[0]],
                     [0.0, sy, 0.5 * heatmap_size[1] - sy * center[1]]])


def box_from_crop(crop, image_size, heatmap_size):
    """The inverse of crop_from_box for a crop of that form (uniform scale, no rotation):
    {'center': [2], 'scale': [2]}."""
    crop = _numpy(crop)
    sx = crop[0, 0]
    s = sx * float(image_size[0]) / float(heatmap_size[0])
    center = np.array([(0.5 * heatmap_size[0] - crop[0, 2]) / sx,
                       (0.5 * heatmap_size[1] - crop[1, 2]) / crop[1, 1]])
    scale = float(image_size[0]) / (200.0 * s)
    return {"center": center, "scale": np.array([scale, scale])}


def _bone_lengths(limb_length, skeleton):
    """Per skeleton bone, from the reference's {(parent, child): mm} dict or an array."""
    if isinstance(limb_length, dict):
        lengths = []
        for parent, child in skeleton.bones:
            key = (int(parent), int(child))
            value = limb_length.get(key, limb_length.get(key[::-1]))
            if value is None:
                raise ValueError(f"limb_length: no length for the limb {key}")
            lengths.append(float(_numpy(value)))
        return lengths
    return list(_numpy(limb_length).reshape(-1))


def _bone_vectors(bone_vectors, skeleton, human_body):
    """[B, 3] bone vectors (child − parent, mm or any length) in the skeleton's IMU limb order
    from the reference's bone vectors: an array in that order, or a dict keyed by the
    reference's IMU bone ids (mapped through human_body.skeleton's `imubone`, else taken in
    key order, which is the preset's order for totalcapture16)."""
    if not isinstance(bone_vectors, dict):
        return _numpy(bone_vectors).reshape(-1, 3)
    if human_body is None:
        vectors = [bone_vectors[k] for k in sorted(bone_vectors)]
    else:
        edge_of = {}
        for node in human_body.skeleton:
            for child, bone in zip(node["children"], node["imubone"]):
                if bone >= 0:
                    edge_of[bone] = (node["idx"], child)
        by_edge = {edge_of[k]: v for k, v in bone_vectors.items()}
        vectors = [by_edge[(int(p), int(c))] for p, c in skeleton.imu_limbs]
    return np.stack([_numpy(v).reshape(3) for v in vectors])


def _unit(vectors):
    """Rows scaled to unit length; a zero row becomes NaN (a missing reading)."""
    norms = np.linalg.norm(vectors, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(norms > 0, vectors / norms, np.nan)


_pipelines = {}


def _camera_key(camera):
    return (camera.distortion, camera.width, camera.height,
            np.concatenate([camera.R.ravel(), camera.T, [camera.fx, camera.fy, camera.cx,
                                                         camera.cy], camera.k, camera.p]).tobytes())


def _pipeline(stage, skeleton, cameras):
    """A one-stage pipeline, kept for the next call with the same stage and cameras (the
    solver keeps its buffers); the limb lengths are given per solve."""
    key = (repr(sorted(stage.items())), skeleton.name, tuple(_camera_key(c) for c in cameras))
    if key not in _pipelines:
        if len(_pipelines) > 8:
            _pipelines.clear()
        _pipelines[key] = orpose.Pipeline([stage], skeleton=skeleton, cameras=cameras,
                                          bone_lengths=[1.0] * skeleton.num_bones)
    return _pipelines[key]


def rpsm(cams, heatmaps, boxes, grid_center, limb_length, pairwise_constraint=None,
         config=None, *, skeleton="totalcapture16", image_size=None, **kwargs):
    """The reference's recursive PSM on orpose's solver: `psm`, or `orpsm` with the
    reference's raw-cosine orientation term when kwargs has do_bone_vectors=True and
    bone_vectors. cams: V camera dicts; heatmaps [V, J, H, W]; boxes: V dicts with center and
    scale (or with `crop`, a heatmap_from_image [2, 3]); grid_center [3] mm (the root);
    limb_length {(parent, child): mm} or per bone; config: the reference's config
    (NETWORK.IMAGE_SIZE, PICT_STRUCT.*). `pairwise_constraint` is not used (the solver builds
    its limb terms from limb_length and the tolerance). Returns the pose [J, 3], mm."""
    if isinstance(skeleton, str):
        skeleton = _preset(skeleton)
    heatmaps = _numpy(heatmaps, np.float32)
    if heatmaps.ndim != 4:
        raise ValueError(f"heatmaps: expected [V, J, H, W], found shape {heatmaps.shape}")
    heatmap_size = (heatmaps.shape[3], heatmaps.shape[2])
    image_size = _get(config, "NETWORK", "IMAGE_SIZE", image_size)
    cameras = [c if isinstance(c, orpose.Camera) else camera_from_reference(c) for c in cams]
    crops = []
    for box in boxes:
        if "crop" in box:
            crops.append(_numpy(box["crop"]).reshape(2, 3))
        elif image_size is None:
            raise ValueError("boxes with center/scale need config.NETWORK.IMAGE_SIZE or "
                             "image_size=(width, height)")
        else:
            crops.append(crop_from_box(box["center"], box["scale"], image_size, heatmap_size))
    with_imu = bool(kwargs.get("do_bone_vectors", False))
    stage = {
        "type": "orpsm" if with_imu else "psm",
        "bins": int(_get(config, "PICT_STRUCT", "FIRST_NBINS", _DEFAULTS["FIRST_NBINS"])),
        "recursive_bins": int(_get(config, "PICT_STRUCT", "RECUR_NBINS",
                                   _DEFAULTS["RECUR_NBINS"])),
        "recursive_levels": int(_get(config, "PICT_STRUCT", "RECUR_DEPTH",
                                     _DEFAULTS["RECUR_DEPTH"])),
        "grid_size_mm": float(_get(config, "PICT_STRUCT", "GRID_SIZE", _DEFAULTS["GRID_SIZE"])),
        "limb_tolerance_mm": float(_get(config, "PICT_STRUCT", "LIMB_LENGTH_TOLERANCE",
                                        _DEFAULTS["LIMB_LENGTH_TOLERANCE"])),
        "root": "ground_truth",  # the grid is centred on grid_center, as in the reference
        "limb_lengths": "template",
    }
    imu = None
    if with_imu:
        stage["orientation_potential"] = "reference"
        imu = _unit(_bone_vectors(kwargs["bone_vectors"], skeleton, kwargs.get("human_body")))
    pipeline = _pipeline(stage, skeleton, cameras)
    center = _numpy(grid_center).reshape(1, 3)
    result = pipeline.solve(heatmaps=heatmaps, crops=np.stack(crops), imu_directions=imu,
                            ground_truth=np.repeat(center, skeleton.num_joints, axis=0),
                            bone_lengths=_bone_lengths(limb_length, skeleton))
    stage_result = result["stages"][-1]
    if not stage_result["solved"]:
        raise RuntimeError(stage_result["error"])
    return result["joints"]


class CamFusion:
    """The reference's ORN fusion (CamFusionModule + the mixing in MultiViewPose.forward):
    called with heatmaps [B·V, J, H, W] (batch-major, view index b·V + v), affine_trans
    [B·V, 3, 3] (image → heatmap), cam_Intri [B·V, 3, 3], cam_R [B·V, 3, 3], cam_T [B·V, 3, 1]
    (mm) and bone_vectors [B, N_imu, 3] (child − parent, in the skeleton's IMU limb order, or
    per batch item a dict as _bone_vectors reads it), it returns λ·H + (1 − λ)·fused on the
    fused joints and H elsewhere, [B·V, J, H, W] float32. Like the reference's ORN the cameras
    are pinholes (cam_Intri, no distortion). Depths: the reference's 100 samples over
    10^2.7 … 10^3.9 mm. Sampling: bilinear (the paper) or "nearest" (the reference's
    grid_sample mode). Limb offsets use each bone vector's own length (as the reference) when
    use_vector_lengths, else `bone_lengths`."""

    def __init__(self, nview, skeleton="totalcapture16", bone_lengths=None, cross_view=True,
                 lambda_=0.5, depth_samples=100, depth_range_mm=(10 ** 2.7, 10 ** 3.9),
                 use_vector_lengths=True, human_body=None, sampling="bilinear"):
        self.nview = int(nview)
        self.skeleton = _preset(skeleton) if isinstance(skeleton, str) else skeleton
        self.bone_lengths = None if bone_lengths is None else list(bone_lengths)
        self.options = {"type": "orn_cross_view" if cross_view else "orn_same_view",
                        "lambda": float(lambda_), "depth_samples": int(depth_samples),
                        "depth_range_mm": [float(d) for d in depth_range_mm],
                        "sampling": str(sampling)}
        self.use_vector_lengths = use_vector_lengths
        self.human_body = human_body
        self._fusers = {}

    def _fuser(self, lengths):
        key = tuple(lengths)
        if key not in self._fusers:
            if len(self._fusers) > 64:
                self._fusers.clear()
            self._fusers[key] = orpose.Fuser(self.skeleton, list(lengths), self.options)
        return self._fusers[key]

    def __call__(self, heatmaps, affine_trans, cam_Intri, cam_R, cam_T, bone_vectors):
        heatmaps = _numpy(heatmaps, np.float32)
        affine, intri = _numpy(affine_trans), _numpy(cam_Intri)
        rotation, center = _numpy(cam_R), _numpy(cam_T).reshape(-1, 3)
        views = self.nview
        if heatmaps.ndim != 4 or heatmaps.shape[0] % views != 0:
            raise ValueError(f"heatmaps: expected [B·V, J, H, W] with V = {views}, found "
                             f"shape {heatmaps.shape}")
        batch = heatmaps.shape[0] // views
        out = np.empty_like(heatmaps)
        for b in range(batch):
            rows = range(b * views, (b + 1) * views)
            vectors = bone_vectors[b] if isinstance(bone_vectors, (list, tuple)) else \
                _numpy(bone_vectors)[b]
            raw = _bone_vectors(vectors, self.skeleton, self.human_body)
            directions = _unit(raw)
            lengths = self._lengths(np.linalg.norm(raw, axis=1))
            cameras = [orpose.Camera(rotation[i].reshape(3, 3), center[i], intri[i][0, 0],
                                     intri[i][1, 1], intri[i][0, 2], intri[i][1, 2],
                                     max(2, int(round(2 * intri[i][0, 2]))),
                                     max(2, int(round(2 * intri[i][1, 2]))))
                       for i in rows]
            crops = np.stack([affine[i].reshape(-1, 3)[:2] for i in rows])
            out[b * views:(b + 1) * views] = self._fuser(lengths)(
                heatmaps[b * views:(b + 1) * views], cameras, crops, directions)
        return out

    def _lengths(self, vector_lengths):
        if self.bone_lengths is None and not self.use_vector_lengths:
            raise ValueError("CamFusion: give bone_lengths or use_vector_lengths=True")
        base = self.bone_lengths
        if base is None:  # bones off the IMU limbs do not enter the fusion
            base = [1.0] * self.skeleton.num_bones
        lengths = list(base)
        if self.use_vector_lengths:
            bone_of = {(int(p), int(c)): i for i, (p, c) in enumerate(self.skeleton.bones)}
            for b, (p, c) in enumerate(self.skeleton.imu_limbs):
                lengths[bone_of[(int(p), int(c))]] = float(vector_lengths[b])
        return lengths
