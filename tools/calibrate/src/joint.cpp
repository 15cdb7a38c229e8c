// Joint refinement: a bundle adjustment of all cameras' intrinsics, the rig poses and the board poses.
#include <tricam/calibrate/calibration.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/calib3d.hpp>

#include "internal.h"

namespace tricam::calib {

namespace {

/** Parameter vector layout: [intrinsics of camera 0..C−1][pose ref → camera for each non-reference camera]
 * [pose board → reference for each view any camera used]; poses as (rvec, t). Intrinsics are
 * fx fy cx cy k1 k2 p1 p2 [k3] — the column order of cv::projectPoints' Jacobian; k3 only where the camera's
 * own calibration estimated it (else it stays 0). */
struct Layout {
  std::size_t cameras = 0, reference = 0;
  std::vector<int> intr_offset, intr_count;  // per camera
  std::vector<std::size_t> views;            // sorted union of the views used
  std::map<std::size_t, int> view_slot;      // view → index into views

  int intrinsics(std::size_t c) const { return intr_offset[c]; }
  int intrinsicsCount(std::size_t c) const { return intr_count[c]; }
  int intrinsicsEnd() const { return intr_offset.back() + intr_count.back(); }
  int camPose(std::size_t c) const {
    const std::size_t k = c < reference ? c : c - 1;
    return intrinsicsEnd() + static_cast<int>(6 * k);
  }
  int boardPose(std::size_t view) const {
    return intrinsicsEnd() + static_cast<int>(6 * (cameras - 1)) + 6 * view_slot.at(view);
  }
  int size() const { return boardPose(views.back()) + 6; }
};

void putPose(cv::Mat& x, int at, const Pose& p) {
  const auto r = p.rvec();
  for (int i = 0; i < 3; ++i) {
    x.at<double>(at + i) = r[i];
    x.at<double>(at + 3 + i) = p.t[i];
  }
}

Pose getPose(const cv::Mat& x, int at) {
  return Pose::fromRvecTvec({x.at<double>(at), x.at<double>(at + 1), x.at<double>(at + 2)},
                            {x.at<double>(at + 3), x.at<double>(at + 4), x.at<double>(at + 5)});
}

CameraModel getModel(const cv::Mat& x, int at, int count, CameraModel m) {
  m.fx = x.at<double>(at);
  m.fy = x.at<double>(at + 1);
  m.cx = x.at<double>(at + 2);
  m.cy = x.at<double>(at + 3);
  for (int i = 0; i < 5; ++i) m.dist[i] = 4 + i < count ? x.at<double>(at + 4 + i) : 0.0;
  return m;
}

class Problem : public cv::LMSolver::Callback {
 public:
  Problem(const Layout& layout, const std::vector<CameraCalibration>& cams, const std::vector<CameraViews>& views,
          const Board& board)
      : layout_(layout), cams_(cams), views_(views) {
    for (const cv::Point3f& p : board.objectPoints()) obj_.emplace_back(p.x, p.y, p.z);
    for (const auto& c : cams) rows_ += static_cast<int>(2 * obj_.size() * c.views.size());
  }

  bool compute(cv::InputArray param, cv::OutputArray err, cv::OutputArray jac) const override {
    const cv::Mat x = param.getMat().reshape(1, param.getMat().total());
    err.create(rows_, 1, CV_64F);
    cv::Mat e = err.getMat();
    cv::Mat J;
    if (jac.needed()) {
      jac.create(rows_, layout_.size(), CV_64F);
      J = jac.getMat();
      J.setTo(0);
    }
    int row = 0;
    for (std::size_t c = 0; c < cams_.size(); ++c) {
      const int in = layout_.intrinsics(c), ni = layout_.intrinsicsCount(c);
      const cv::Matx33d K(x.at<double>(in), 0, x.at<double>(in + 2), 0, x.at<double>(in + 1), x.at<double>(in + 3),
                          0, 0, 1);
      cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
      for (int i = 4; i < ni; ++i) D.at<double>(i - 4) = x.at<double>(in + i);
      for (std::size_t v : cams_[c].views) {
        const int bp = layout_.boardPose(v);
        const cv::Mat r1 = x.rowRange(bp, bp + 3), t1 = x.rowRange(bp + 3, bp + 6);
        cv::Mat r3, t3, dr3dr1, dr3dt1, dr3dr2, dr3dt2, dt3dr1, dt3dt1, dt3dr2, dt3dt2;
        const bool is_ref = c == layout_.reference;
        if (is_ref) {
          r3 = r1.clone();
          t3 = t1.clone();
        } else {
          const int cp = layout_.camPose(c);
          cv::composeRT(r1, t1, x.rowRange(cp, cp + 3), x.rowRange(cp + 3, cp + 6), r3, t3, dr3dr1, dr3dt1, dr3dr2,
                        dr3dt2, dt3dr1, dt3dt1, dt3dr2, dt3dt2);
        }
        std::vector<cv::Point2d> proj;
        cv::Mat pj;  // 2N × 15: rvec, tvec, (fx, fy), (cx, cy), k1 k2 p1 p2 k3
        if (J.empty()) cv::projectPoints(obj_, r3, t3, K, D, proj);
        else cv::projectPoints(obj_, r3, t3, K, D, proj, pj);
        const Corners seen = viewCorners(views_[c], cams_[c], v);
        for (std::size_t i = 0; i < proj.size(); ++i) {
          e.at<double>(row + 2 * static_cast<int>(i)) = proj[i].x - seen[i].x;
          e.at<double>(row + 2 * static_cast<int>(i) + 1) = proj[i].y - seen[i].y;
        }
        if (!J.empty()) {
          const int n = static_cast<int>(2 * proj.size());
          cv::Mat block = J.rowRange(row, row + n);
          pj.colRange(6, 6 + ni).copyTo(block.colRange(in, in + ni));
          const cv::Mat jr3 = pj.colRange(0, 3), jt3 = pj.colRange(3, 6);
          if (is_ref) {
            jr3.copyTo(block.colRange(bp, bp + 3));
            jt3.copyTo(block.colRange(bp + 3, bp + 6));
          } else {
            const int cp = layout_.camPose(c);
            block.colRange(bp, bp + 3) += jr3 * dr3dr1 + jt3 * dt3dr1;
            block.colRange(bp + 3, bp + 6) += jr3 * dr3dt1 + jt3 * dt3dt1;
            block.colRange(cp, cp + 3) += jr3 * dr3dr2 + jt3 * dt3dr2;
            block.colRange(cp + 3, cp + 6) += jr3 * dr3dt2 + jt3 * dt3dt2;
          }
        }
        row += static_cast<int>(2 * proj.size());
      }
    }
    return true;
  }

 private:
  const Layout& layout_;
  const std::vector<CameraCalibration>& cams_;
  const std::vector<CameraViews>& views_;
  std::vector<cv::Point3d> obj_;  // double, so that the projections come out in double
  int rows_ = 0;
};

}  // namespace

void refineJointly(RigCalibration& cal, const std::vector<CameraViews>& cameras, const Board& board) {
  Layout L;
  L.cameras = cal.cameras.size();
  L.reference = cal.reference;
  for (const auto& c : cal.cameras) {
    L.intr_offset.push_back(L.intr_offset.empty() ? 0 : L.intr_offset.back() + L.intr_count.back());
    L.intr_count.push_back(c.k3_free ? 9 : 8);
  }
  std::map<std::string, const PairCalibration*> pair_of;
  for (const auto& p : cal.pairs) pair_of[p.camera] = &p;
  auto refToCam = [&](std::size_t c) { return c == cal.reference ? Pose{} : pair_of.at(cal.cameras[c].name)->pose; };

  // Initial board → reference pose of each view: from the reference's own calibration if it used the view,
  // else through the first camera that did.
  std::map<std::size_t, Pose> board_to_ref;
  for (std::size_t c : std::vector<std::size_t>{cal.reference}) {
    for (std::size_t k = 0; k < cal.cameras[c].views.size(); ++k)
      board_to_ref[cal.cameras[c].views[k]] = cal.cameras[c].board_poses[k];
  }
  for (std::size_t c = 0; c < L.cameras; ++c)
    for (std::size_t k = 0; k < cal.cameras[c].views.size(); ++k)
      if (!board_to_ref.count(cal.cameras[c].views[k]))
        board_to_ref[cal.cameras[c].views[k]] = refToCam(c).inverse().compose(cal.cameras[c].board_poses[k]);
  for (const auto& [v, p] : board_to_ref) {
    L.view_slot[v] = static_cast<int>(L.views.size());
    L.views.push_back(v);
  }

  cv::Mat x(L.size(), 1, CV_64F);
  for (std::size_t c = 0; c < L.cameras; ++c) {
    const CameraModel& m = cal.cameras[c].model;
    const double in[9] = {m.fx, m.fy, m.cx, m.cy, m.dist[0], m.dist[1], m.dist[2], m.dist[3], m.dist[4]};
    for (int i = 0; i < L.intrinsicsCount(c); ++i) x.at<double>(L.intrinsics(c) + i) = in[i];
    if (c != cal.reference) putPose(x, L.camPose(c), refToCam(c));
  }
  for (const auto& [v, p] : board_to_ref) putPose(x, L.boardPose(v), p);

  auto problem = cv::makePtr<Problem>(L, cal.cameras, cameras, board);
  cv::LMSolver::create(problem, 300, 1e-12)->run(x);

  // Write back models and poses, then the per-camera and per-pair errors with the refined parameters.
  for (std::size_t c = 0; c < L.cameras; ++c)
    cal.cameras[c].model = getModel(x, L.intrinsics(c), L.intrinsicsCount(c), cal.cameras[c].model);
  for (auto& p : cal.pairs)
    for (std::size_t c = 0; c < L.cameras; ++c)
      if (cal.cameras[c].name == p.camera) p.pose = getPose(x, L.camPose(c));
  auto boardToCam = [&](std::size_t c, std::size_t v) {
    const Pose b = getPose(x, L.boardPose(v));
    return c == cal.reference ? b : getPose(x, L.camPose(c)).compose(b);
  };
  double total = 0;
  std::size_t total_n = 0;
  cal.camera_joint_rms.assign(L.cameras, 0.0);
  for (std::size_t c = 0; c < L.cameras; ++c) {
    std::vector<Pose> poses;
    std::vector<Corners> seen;
    for (std::size_t v : cal.cameras[c].views) {
      poses.push_back(boardToCam(c, v));
      seen.push_back(viewCorners(cameras[c], cal.cameras[c], v));
    }
    const double r = reprojectionRms(cal.cameras[c].model, board, poses, seen);
    cal.camera_joint_rms[c] = r;
    const std::size_t n = poses.size() * static_cast<std::size_t>(board.corners.area());
    total += r * r * static_cast<double>(n);
    total_n += n;
  }
  cal.joint_rms = total_n ? std::sqrt(total / static_cast<double>(total_n)) : 0.0;
  cal.joint = true;

  const std::size_t ref = cal.reference;
  for (auto& p : cal.pairs) {
    std::size_t c = 0;
    while (cal.cameras[c].name != p.camera) ++c;
    std::vector<Corners> pr, pc;
    double sum = 0;
    p.view_rms.clear();
    for (std::size_t v : p.views) {
      pr.push_back(viewCorners(cameras[ref], cal.cameras[ref], v));
      pc.push_back(viewCorners(cameras[c], cal.cameras[c], v));
      const double er = reprojectionRms(cal.cameras[ref].model, board, {boardToCam(ref, v)}, {pr.back()});
      const double ec = reprojectionRms(cal.cameras[c].model, board, {boardToCam(c, v)}, {pc.back()});
      p.view_rms.push_back(std::sqrt(0.5 * (er * er + ec * ec)));
      sum += er * er + ec * ec;
    }
    p.rms = p.views.empty() ? 0.0 : std::sqrt(sum / (2.0 * static_cast<double>(p.views.size())));
    p.epipolar_error = epipolarError(cal.cameras[ref].model, cal.cameras[c].model, p.pose, pr, pc);
  }
  cal.rig = buildRig(cal);
}

}  // namespace tricam::calib
