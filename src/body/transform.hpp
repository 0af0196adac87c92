// Homogeneous transforms of the kinematic chain (thesis Eq. 5.6-5.12).
#pragma once

#include <Eigen/Geometry>

namespace vitruvian::body {

using Transform = Eigen::Isometry3d;

/// R_x(phi), Eq. 5.8.
Eigen::Matrix3d rotation_x(double phi);
/// R_y(theta), Eq. 5.9.
Eigen::Matrix3d rotation_y(double theta);
/// R_z(psi), Eq. 5.10.
Eigen::Matrix3d rotation_z(double psi);
/// Euler ZYX: R_z(psi) R_y(theta) R_x(phi), the rotation part of Eq. 5.12.
Eigen::Matrix3d euler_zyx(double phi, double theta, double psi);
/// The angles (phi, theta, psi) of a rotation, inverse of euler_zyx
/// (theta in [-pi/2, pi/2]).
Eigen::Vector3d euler_zyx_angles(const Eigen::Matrix3d& r);
/// T_t R_z(psi) R_y(theta) R_x(phi), Eq. 5.12.
Transform joint_transform(const Eigen::Vector3d& t, double phi, double theta, double psi);

}  // namespace vitruvian::body
