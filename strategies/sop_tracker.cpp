#include "strategies/sop_tracker.hpp"

#include <cmath>

#include "framework/core/rotation.hpp"

namespace poltrack {

SopTracker::SopTracker(const SopTrackerOptions& o) : o_(o) {}

void SopTracker::acquire(const Stokes& z) {
  s_ = z.normalized();
  // The tangent basis from the coordinate axis least aligned with s.
  const Eigen::Vector3d a = std::abs(s_.x()) <= std::abs(s_.y()) && std::abs(s_.x()) <= std::abs(s_.z())
                                ? Eigen::Vector3d(1.0, 0.0, 0.0)
                            : std::abs(s_.y()) <= std::abs(s_.z()) ? Eigen::Vector3d(0.0, 1.0, 0.0)
                                                                   : Eigen::Vector3d(0.0, 0.0, 1.0);
  e1_ = a.cross(s_).normalized();
  e2_ = s_.cross(e1_);
  w_.setZero();
  since_orthonormal_ = 0;
  const double m2 = o_.measurement_noise * o_.measurement_noise, r2 = o_.rate_prior * o_.rate_prior;
  p_.setZero();
  p_.diagonal() << m2, m2, r2, r2, r2;
  acquired_ = true;
}

void SopTracker::reorthonormalize() {
  s_ *= 1.0 / std::sqrt(s_.squaredNorm());
  e1_ -= e1_.dot(s_) * s_;
  e1_ *= 1.0 / std::sqrt(e1_.squaredNorm());
  e2_ = s_.cross(e1_);
}

const SopTracker::Step& SopTracker::step() const {
  if (step_.w == w_) return step_;  // ahead(1) computed the next predict()'s step
  const Eigen::Vector3d phi = w_ * o_.period_s;
  const double theta = phi.norm();
  // Exp(phi) as a quaternion, and the left Jacobian's coefficients a = (1 - cos)/theta^2,
  // b = (theta - sin)/theta^3, from the half angle's sine and cosine (series near 0).
  const double sh = std::sin(0.5 * theta), ch = std::cos(0.5 * theta);
  const double t2 = theta * theta;
  const bool small = theta < 1e-4;
  const double k = small ? 0.5 - t2 / 48.0 : sh / theta;
  step_.a = small ? 0.5 - t2 / 24.0 : 2.0 * sh * sh / t2;
  step_.b = small ? 1.0 / 6.0 - t2 / 120.0 : (theta - 2.0 * sh * ch) / (t2 * theta);
  step_.q = Eigen::Quaterniond(ch, k * phi.x(), k * phi.y(), k * phi.z());
  step_.phi = phi;
  step_.w = w_;
  return step_;
}

Eigen::Matrix<double, 2, 3> SopTracker::rate_block(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, const Step& st,
                                                   double period_s) {
  // Rows of B: x' J_l = x + a (x x phi) + b ((x x phi) x phi), for x = e2' and -e1'.
  auto row = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d c = x.cross(st.phi);
    return Eigen::RowVector3d((x + st.a * c + st.b * c.cross(st.phi)).transpose() * period_s);
  };
  Eigen::Matrix<double, 2, 3> bm;
  bm.row(0) = row(e2);
  bm.row(1) = row(-e1);
  return bm;
}

SopTracker::Matrix5 SopTracker::transition() const {
  const Step& st = step();
  Matrix5 f = Matrix5::Identity();
  f.topRightCorner<2, 3>() = rate_block(st.q * e1_, st.q * e2_, st, o_.period_s);
  return f;
}

void SopTracker::predict() {
  const double t = o_.period_s;
  const Step& st = step();
  s_ = st.q * s_;
  e1_ = st.q * e1_;
  e2_ = st.q * e2_;
  // A rotation keeps the frame orthonormal up to rounding; it is restored every 64
  // predictions (update() moves the frame with the SOP exactly).
  if ((++since_orthonormal_ & 63) == 0) reorthonormalize();

  const Eigen::Matrix<double, 2, 3> bm = rate_block(e1_, e2_, st, t);

  const Eigen::Matrix<double, 2, 3> c = p_.topRightCorner<2, 3>();
  const Eigen::Matrix3d d = p_.bottomRightCorner<3, 3>();
  const Eigen::Matrix<double, 2, 3> bd = bm * d;
  const Eigen::Matrix2d bc = bm * c.transpose();
  const double qs = o_.sop_noise * o_.sop_noise * t, qw = o_.rate_noise * o_.rate_noise * t;
  Eigen::Matrix2d aa = p_.topLeftCorner<2, 2>() + bc + bc.transpose() + bd * bm.transpose();
  aa.diagonal().array() += qs;
  p_.topLeftCorner<2, 2>() = aa;
  p_.topRightCorner<2, 3>() = c + bd;
  p_.bottomLeftCorner<3, 2>() = (c + bd).transpose();
  p_.bottomRightCorner<3, 3>().diagonal().array() += qw;
}

bool SopTracker::update(const Stokes& z) {
  // The residual: the tangent displacement from s to z (log map), in (e1, e2).
  const double u1 = e1_.dot(z), u2 = e2_.dot(z), c = s_.dot(z);
  const double sn2 = u1 * u1 + u2 * u2, sn = std::sqrt(sn2);  // sin of the angle; z is a unit vector
  // angle / sin(angle): its series below 0.05 rad (error < 1e-12), atan2 beyond.
  const double scale = c > 0.0 && sn < 0.05 ? 1.0 + sn2 * (1.0 / 6.0 + sn2 * (3.0 / 40.0))
                       : sn > 1e-300        ? std::atan2(sn, c) / sn
                                            : 1.0;
  const double angle = scale * sn;
  const Eigen::Vector2d r(scale * u1, scale * u2);
  innovation_angle_ = angle;

  const double m2 = o_.measurement_noise * o_.measurement_noise;
  Eigen::Matrix2d s = p_.topLeftCorner<2, 2>();
  s.diagonal().array() += m2;
  const double det = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);
  if (!(det > 0.0) || !std::isfinite(det)) return false;
  Eigen::Matrix2d sinv;
  sinv << s(1, 1), -s(0, 1), -s(1, 0), s(0, 0);
  sinv /= det;
  nis_ = r.dot(sinv * r);
  if (!(nis_ <= o_.gate)) return false;

  const Eigen::Matrix<double, 5, 2> gain = p_.leftCols<2>() * sinv;
  const Eigen::Matrix<double, 5, 1> dx = gain * r;
  p_ -= gain * p_.topRows<2>();
  p_ = 0.5 * (p_ + p_.transpose()).eval();

  // The rotation Exp(s x u) carries s to cos|u| s + sin|u| u/|u| and a tangent vector
  // e to e - (e.u) ((1 - cos|u|)/|u|^2 u + sin|u|/|u| s): the frame moves with the SOP.
  // Series below 0.01 rad (error < 1e-15).
  const Eigen::Vector3d u = dx(0) * e1_ + dx(1) * e2_;
  const double n2 = u.squaredNorm();
  double cs, sc, vc;  // cos|u|, sin|u|/|u|, (1 - cos|u|)/|u|^2
  if (n2 < 1e-4) {
    cs = 1.0 - n2 * (0.5 - n2 / 24.0);
    sc = 1.0 - n2 * (1.0 / 6.0 - n2 / 120.0);
    vc = 0.5 - n2 / 24.0;
  } else {
    const double n = std::sqrt(n2);
    cs = std::cos(n);
    sc = std::sin(n) / n;
    vc = (1.0 - cs) / n2;
  }
  const Eigen::Vector3d along = vc * u + sc * s_;
  e1_ -= dx(0) * along;  // e1 . u = dx(0), e2 . u = dx(1)
  e2_ -= dx(1) * along;
  s_ = cs * s_ + sc * u;
  w_ += dx.tail<3>();
  return true;
}

Stokes SopTracker::ahead(double periods) const {
  if (periods == 1.0) return step().q * s_;
  return rotation_from_vector(w_ * (periods * o_.period_s)) * s_;
}

}  // namespace poltrack
