#include <tricam/core/camera.h>

#include <algorithm>
#include <cmath>

namespace tricam {

bool CameraModel::hasDistortion() const {
  return std::any_of(dist.begin(), dist.end(), [](double d) { return d != 0.0; });
}

void CameraModel::normalizedToPixel(double x, double y, double& u, double& v) const {
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  u = fx * xd + cx;
  v = fy * yd + cy;
}

bool CameraModel::pixelToNormalized(double u, double v, double& x, double& y) const {
  const double xd = (u - cx) / fx, yd = (v - cy) / fy;
  x = xd;
  y = yd;
  if (!hasDistortion()) return true;
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  for (int it = 0; it < 50; ++it) {
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // d radial / d r2
    const double fxv = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) - xd;
    const double fyv = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y - yd;
    // Jacobian of the distortion map.
    const double j11 = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
    const double j12 = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    const double j21 = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    const double j22 = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
    const double det = j11 * j22 - j12 * j21;
    if (!(std::abs(det) > 1e-15)) return false;
    const double dx = (j22 * fxv - j12 * fyv) / det;
    const double dy = (-j21 * fxv + j11 * fyv) / det;
    x -= dx;
    y -= dy;
    if (std::abs(dx) + std::abs(dy) < 1e-14) return std::isfinite(x) && std::isfinite(y);
  }
  const double r2 = x * x + y * y;
  double uu, vv;
  normalizedToPixel(x, y, uu, vv);
  return std::isfinite(r2) && std::abs(uu - u) + std::abs(vv - v) < 1e-6;
}

double CameraModel::maxValidRadius2() const {
  // Distorted radius along a ray: r·(1 + k1 r² + k2 r⁴ + k3 r⁶). Its derivative in r is
  // 1 + 3 k1 r² + 5 k2 r⁴ + 7 k3 r⁶; the map folds back where that reaches zero.
  const double k1 = dist[0], k2 = dist[1], k3 = dist[4];
  // The image corners' normalized radius bounds what the calibration can speak for; allow 1.5× of it.
  double corner_r2 = 0.0;
  if (fx > 0 && fy > 0 && width > 0 && height > 0) {
    const double us[2] = {0.0, width - 1.0}, vs[2] = {0.0, height - 1.0};
    for (double u : us)
      for (double v : vs) {
        double x = (u - cx) / fx, y = (v - cy) / fy;
        if (!pixelToNormalized(u, v, x, y)) {
          x = (u - cx) / fx;
          y = (v - cy) / fy;
        }
        corner_r2 = std::max(corner_r2, x * x + y * y);
      }
  }
  double limit = corner_r2 > 0 ? corner_r2 * 2.25 : 1e6;
  if (!hasDistortion()) return limit;
  // Walk r² upwards to the first fold.
  const double step = limit / 4000.0;
  for (double r2 = step; r2 <= limit; r2 += step) {
    const double d = 1.0 + r2 * (3.0 * k1 + r2 * (5.0 * k2 + 7.0 * k3 * r2));
    if (d <= 0.05) return std::max(step, r2 - step);
  }
  return limit;
}

namespace {
void matmul(const std::array<double, 9>& a, const std::array<double, 9>& b, std::array<double, 9>& c) {
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c[r * 3 + k] = a[r * 3] * b[k] + a[r * 3 + 1] * b[3 + k] + a[r * 3 + 2] * b[6 + k];
}
}  // namespace

Pose Pose::inverse() const {
  Pose inv;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) inv.R[r * 3 + c] = R[c * 3 + r];
  for (int r = 0; r < 3; ++r) inv.t[r] = -(inv.R[r * 3] * t[0] + inv.R[r * 3 + 1] * t[1] + inv.R[r * 3 + 2] * t[2]);
  return inv;
}

Pose Pose::compose(const Pose& other) const {
  Pose out;
  matmul(R, other.R, out.R);
  double tt[3];
  apply(other.t.data(), tt);
  out.t = {tt[0], tt[1], tt[2]};
  return out;
}

void Pose::apply(const double in[3], double out[3]) const {
  for (int r = 0; r < 3; ++r) out[r] = R[r * 3] * in[0] + R[r * 3 + 1] * in[1] + R[r * 3 + 2] * in[2] + t[r];
}

std::array<double, 3> Pose::targetOriginInSource() const {
  const Pose inv = inverse();
  return inv.t;
}

Pose Pose::fromBoardExtrinsics(const Pose& board_to_1, const Pose& board_to_2) {
  // x1 = R1 xb + t1, x2 = R2 xb + t2  ⇒  x2 = R2 R1⁻¹ (x1 − t1) + t2.
  return board_to_2.compose(board_to_1.inverse());
}

Pose Pose::fromRvecTvec(const std::array<double, 3>& rv, const std::array<double, 3>& tv) {
  Pose p;
  p.t = tv;
  const double th = std::sqrt(rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2]);
  if (th < 1e-15) return p;
  const double kx = rv[0] / th, ky = rv[1] / th, kz = rv[2] / th;
  const double c = std::cos(th), s = std::sin(th), C = 1.0 - c;
  p.R = {c + kx * kx * C,      kx * ky * C - kz * s, kx * kz * C + ky * s,
         ky * kx * C + kz * s, c + ky * ky * C,      ky * kz * C - kx * s,
         kz * kx * C - ky * s, kz * ky * C + kx * s, c + kz * kz * C};
  return p;
}

std::array<double, 3> Pose::rvec() const {
  const double tr = R[0] + R[4] + R[8];
  const double c = std::max(-1.0, std::min(1.0, (tr - 1.0) / 2.0));
  const double th = std::acos(c);
  if (th < 1e-12) return {0, 0, 0};
  if (std::abs(th - M_PI) < 1e-6) {
    // Near π: axis magnitudes from the diagonal; the signs relative to the largest component from the
    // symmetric part R + Rᵀ ≈ 2 k kᵀ (the off-diagonals next to a ~0 component carry no sign information).
    double k[3] = {std::sqrt(std::max(0.0, (R[0] + 1) / 2)), std::sqrt(std::max(0.0, (R[4] + 1) / 2)),
                   std::sqrt(std::max(0.0, (R[8] + 1) / 2))};
    const int m = (k[0] >= k[1] && k[0] >= k[2]) ? 0 : (k[1] >= k[2] ? 1 : 2);
    for (int j = 0; j < 3; ++j)
      if (j != m && R[m * 3 + j] + R[j * 3 + m] < 0) k[j] = -k[j];
    return {k[0] * th, k[1] * th, k[2] * th};
  }
  const double s = 2.0 * std::sin(th);
  return {(R[7] - R[5]) / s * th, (R[2] - R[6]) / s * th, (R[3] - R[1]) / s * th};
}

}  // namespace tricam
