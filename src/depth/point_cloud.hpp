// Motion-attributed (6D) point clouds (thesis 4.3): positions in metres,
// velocities in metres per second where a method measured one; PCD and PLY
// files; the merging of spacetime velocities into a dense cloud (Eq. 4.4);
// the ground plane (given, or found by RANSAC) and the height band of 4.3.1.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace vitruvian::depth {

struct Point6 {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  bool has_velocity = false;
};
using PointCloud = std::vector<Point6>;

/// The cell of a point on a grid of `size` metres (voxel maps), and its hash.
using VoxelKey = std::array<long, 3>;
inline VoxelKey voxel_key(const Eigen::Vector3d& p, double size) {
  return {static_cast<long>(std::floor(p.x() / size)), static_cast<long>(std::floor(p.y() / size)),
          static_cast<long>(std::floor(p.z() / size))};
}
struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    return static_cast<std::size_t>(k[0] * 73856093L ^ k[1] * 19349663L ^ k[2] * 83492791L);
  }
};

/// The most a PCD binary_compressed block may expand to (1 GiB: 33 million
/// points of x y z vx vy vz rgb, a hundred 640x480 frames in one cloud).
inline constexpr std::uintmax_t kMaxCompressedCloudBytes = std::uintmax_t{1} << 30;

/// The largest coordinate (metres) and velocity component (metres per
/// second) a cloud file may hold.
inline constexpr double kMaxCloudCoordinate = 1e6;

/// Reads x y z (and vx vy vz when present) from a PCD (ascii, binary or
/// PCL's binary_compressed) or PLY (ascii or binary_little_endian) file.
/// FileError on an unknown format, missing fields, a field of a size its type
/// cannot have, an ascii row with more or fewer values than the fields'
/// COUNTs, a point count the bytes after the header cannot hold, or a
/// compressed block whose sizes disagree with the header, the file or
/// kMaxCompressedCloudBytes (all checked before anything is allocated) or
/// whose LZF data is corrupt, or a coordinate or velocity beyond
/// kMaxCloudCoordinate. Points with a NaN or infinite coordinate are no
/// measurement and left out; a NaN velocity means none was measured.
PointCloud read_cloud(const std::filesystem::path& path);
/// Writes an ascii PLY with x y z vx vy vz (atomically).
void write_ply(const std::filesystem::path& path, const PointCloud& cloud);

struct VelocityMergeOptions {
  double radius = 0.15;    ///< neighbourhood delta_S < 1 of Eq. 4.4, metres
  double sigma_z = 0.292;  ///< Sigma_z: weight of the depth difference (6.1); x, y weigh 1
  double rho = 1.0;        ///< velocity scale rho of Eq. 4.4
  void check() const;
};

/// Eq. 4.4: each dense point gets rho times the mean velocity of the sparse
/// (spacetime) points in its ellipsoid neighbourhood; points with none keep
/// has_velocity = false. Both clouds in the camera frame (z = depth).
void merge_velocities(PointCloud& dense, const PointCloud& sparse,
                      const VelocityMergeOptions& options);

/// The ground plane as the rigid map world_from_camera: world z is up, z = 0
/// the floor, the camera above the origin.
struct GroundPlane {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< world_from_camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  /// A camera `height` metres above the floor, its optical axis `pitch_deg`
  /// below the horizon (90: looking straight down), rolled by `roll_deg`.
  static GroundPlane from_pose(double height, double pitch_deg, double roll_deg = 0.0);
  /// The plane n . X + d = 0 in camera coordinates (n is normalised and
  /// turned towards the camera).
  static GroundPlane from_plane(const Eigen::Vector3d& normal, double d);
  Eigen::Vector3d to_world(const Eigen::Vector3d& camera_point) const {
    return rotation * camera_point + translation;
  }
  Eigen::Vector3d camera_height() const { return translation; }
};

struct RansacOptions {
  int iterations = 300;
  double tolerance = 0.03;  ///< inlier distance at the camera, metres
  /// Inlier distance growth per metre of depth (stereo depth noise grows
  /// with range; 1 cm per metre keeps a floor 3 m away within 6 cm).
  double tolerance_per_m = 0.01;
  /// Only planes whose normal is within this angle of `up_hint` (camera
  /// frame) count; 90: any orientation (forward, tilted, overhead mounts).
  double max_tilt_deg = 90.0;
  /// The camera's likely "up" (image up for a level camera). A plane's
  /// inlier count is weighed by 1 + up_weight * max(0, n . up_hint), n
  /// turned towards the camera: of a floor and a wall of one size the floor
  /// wins, a plane above the camera (a ceiling) gets no bonus, and an
  /// overhead camera's floor (normal along the optical axis), by far the
  /// largest plane it sees, still wins.
  Eigen::Vector3d up_hint{0.0, -1.0, 0.0};
  double up_weight = 1.0;
  /// Planes nearer the camera than this (metres) are no floor (a blur of
  /// wrong matches close to the lens can be flat too).
  double min_distance = 0.2;
  std::uint64_t seed = 1;
  void check() const;
};
/// The largest plane of the cloud (camera frame) by the weighed inlier
/// count above, refined by least squares on its inliers. Throws Error when
/// no plane holds 3 % of the points.
GroundPlane estimate_ground(const PointCloud& camera_cloud, const RansacOptions& options,
                            double* inlier_share = nullptr);

/// A ground plane read back as a mount: the camera `height` above the floor,
/// its optical axis `pitch_deg` below the horizon (90: straight down) and
/// rolled by `roll_deg` (GroundPlane::from_pose's parameters; the yaw about
/// the vertical is the world frame's choice).
struct CameraMount {
  double height = 0, pitch_deg = 0, roll_deg = 0;
};
CameraMount camera_mount(const GroundPlane& ground);

/// Camera-frame cloud to world coordinates, keeping points with
/// min_height <= z <= max_height (4.3.1: only points within a band above the floor).
PointCloud to_world(const PointCloud& camera_cloud, const GroundPlane& ground, double min_height,
                    double max_height);

}  // namespace vitruvian::depth
