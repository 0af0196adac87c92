#include "body/transform.hpp"

#include <algorithm>
#include <cmath>

namespace vitruvian::body {

Eigen::Matrix3d rotation_x(double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}

Eigen::Matrix3d rotation_y(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3d r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}

Eigen::Matrix3d rotation_z(double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

Eigen::Matrix3d euler_zyx(double phi, double theta, double psi) {
  return rotation_z(psi) * rotation_y(theta) * rotation_x(phi);
}

Eigen::Vector3d euler_zyx_angles(const Eigen::Matrix3d& r) {
  // r = Rz Ry Rx: r(2,0) = -sin(theta), r(2,1) = cos(theta) sin(phi), r(1,0) = cos(theta) sin(psi).
  const double theta = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  double phi, psi;
  if (std::abs(std::cos(theta)) > 1e-9) {
    phi = std::atan2(r(2, 1), r(2, 2));
    psi = std::atan2(r(1, 0), r(0, 0));
  } else {  // gimbal lock: only phi - psi (or phi + psi) is defined; put it all in phi
    psi = 0.0;
    phi = std::atan2(-r(1, 2), r(1, 1));
  }
  return {phi, theta, psi};
}

Transform joint_transform(const Eigen::Vector3d& t, double phi, double theta, double psi) {
  Transform tr = Transform::Identity();
  tr.linear() = euler_zyx(phi, theta, psi);
  tr.translation() = t;
  return tr;
}

}  // namespace vitruvian::body
