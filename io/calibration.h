#ifndef ORPOSE_IO_CALIBRATION_H_
#define ORPOSE_IO_CALIBRATION_H_

#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/camera.h"

namespace orpose {

// Camera calibration importers. Every format is converted here, at the border, to orpose's
// convention: millimetres, point_in_cam = R (X − T) with T the camera centre in the world.
// The formats below store x_cam = R X + t instead, so T = −Rᵀ t (times the unit scale).
// Errors name the file and the camera, key or line. docs/own_data.md describes each format.

// The calibration file formats `orpose import --calib_format` accepts.
enum class CalibrationFormat {
  kToml,         // anipose / aniposelib / Pose2Sim calibration TOML
  kEasyMocap,    // EasyMocap intri.yml + extri.yml (OpenCV FileStorage)
  kOpenCv,       // OpenCV FileStorage YAML/XML, one camera per file
  kTotalCapture, // Total Capture calibration.txt
  kH36m,         // Human3.6M cameras.h5 (the 3d-pose-baseline release)
};
absl::StatusOr<CalibrationFormat> ParseCalibrationFormat(const std::string& name);
inline constexpr char kCalibrationFormatNames[] = "toml, easymocap, opencv, totalcapture, h36m";

struct CalibrationImportOptions {
  // Millimetres per unit of the file's translations; the format's default when <= 0:
  // toml m (1000; Pose2Sim writes metres), easymocap m, opencv mm, totalcapture m, h36m mm.
  double scale_to_mm = 0.0;
  std::string h36m_subject = "S1";  // h36m: which subject's cameras ("S1" or "subject1")
};

// `paths`: toml, totalcapture, h36m one file; easymocap the intri.yml and the extri.yml (or
// the folder holding both); opencv one file per camera.
absl::StatusOr<std::vector<Camera>> ImportCalibration(CalibrationFormat format,
                                                      const std::vector<std::string>& paths,
                                                      const CalibrationImportOptions& options);

absl::StatusOr<std::vector<Camera>> ReadAniposeToml(const std::string& path, double scale_to_mm);
absl::StatusOr<std::vector<Camera>> ReadEasyMocap(const std::string& intri_path,
                                                  const std::string& extri_path,
                                                  double scale_to_mm);
absl::StatusOr<Camera> ReadOpenCvCamera(const std::string& path, double scale_to_mm);
absl::StatusOr<std::vector<Camera>> ReadTotalCaptureCalibration(const std::string& path,
                                                                double scale_to_mm);
absl::StatusOr<std::vector<Camera>> ReadH36mCameras(const std::string& path,
                                                    const std::string& subject,
                                                    double scale_to_mm);

// The camera x_cam = R X + t (t in file units, × scale_to_mm) in orpose's form. R must be a
// rotation to 1e-3 (it is then re-orthonormalised by SVD, as printed files round it);
// otherwise InvalidArgument "<where>: camera '<name>': rotation is not orthonormal ...".
// The intrinsics come from K (fx = K00, fy = K11, cx = K02, cy = K12); `distortion` holds
// OpenCV's k1 k2 p1 p2 [k3] (0 to 5 values; none → Distortion::kNone).
absl::StatusOr<Camera> CameraFromOpenCv(const std::string& where, const std::string& name,
                                        const Eigen::Matrix3d& K,
                                        const std::vector<double>& distortion,
                                        const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                        double scale_to_mm, int width, int height);

// Writes `cameras` as an anipose / Pose2Sim calibration TOML (tables cam_0, cam_1, ...;
// translations in mm / `mm_per_unit`, e.g. 1000 for metres), all or nothing.
absl::Status WriteAniposeToml(const std::vector<Camera>& cameras, const std::string& path,
                              double mm_per_unit);

// Rodrigues vector → rotation matrix.
Eigen::Matrix3d RotationFromRodrigues(const Eigen::Vector3d& rvec);

// Checks a rig before a run (InvalidArgument naming `where` and the camera):
//  - a likely unit error: the camera centres span less than 100 mm (metres read as mm);
//  - a camera that faces away: the point nearest to all optical axes (least squares) lies
//    behind it (needs >= 2 cameras with non-parallel axes; a transposed rotation does this).
absl::Status CheckRig(const std::vector<Camera>& cameras, const std::string& where);

// Checks the cameras against detected keypoints (`keypoints`: frames × views of 3 × J, the
// views in camera order). Per frame and joint seen in >= 2 views, X = the point nearest to
// the views' rays (least squares); per camera, over all such points:
//  - more than half of them behind it → "camera '<name>' faces away from where the points
//    triangulate" (a transposed rotation, or world_from_cam given for cam_from_world);
//  - a median reprojection error above 1.5% of the image diagonal → "camera '<name>' does not
//    fit the keypoints" (wrong camera order, units or rotation convention).
// InvalidArgument naming `where` and the camera; OK when no point triangulates.
absl::Status CheckCamerasAgainstKeypoints(const std::vector<Camera>& cameras,
                                          const std::vector<std::vector<Eigen::Matrix3Xd>>& keypoints,
                                          const std::string& where);

}  // namespace orpose

#endif  // ORPOSE_IO_CALIBRATION_H_
