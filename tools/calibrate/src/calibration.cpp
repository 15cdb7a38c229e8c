// Per-camera intrinsics (Zhang, cv::calibrateCamera), pairwise poses (cv::stereoCalibrate, intrinsics fixed),
// epipolar error and the rig.
#include <tricam/calibrate/calibration.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>

#include <opencv2/calib3d.hpp>

#include "internal.h"

namespace tricam::calib {

namespace {

std::string sizeStr(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

/// "a, b, c" — at most `max` names, then "… (N in all)".
std::string listFiles(const CameraViews& v, const std::vector<std::size_t>& idx, std::size_t max = 12) {
  std::string s;
  for (std::size_t k = 0; k < idx.size() && k < max; ++k) s += (k ? ", " : "") + v.labels[idx[k]];
  if (idx.size() > max) s += ", … (" + std::to_string(idx.size()) + " in all)";
  return s;
}

std::string cameraTag(const CameraViews& v) { return "camera '" + v.name + "'"; }

CameraModel modelFromCv(const cv::Mat& K, const cv::Mat& D, cv::Size size) {
  CameraModel m;
  m.width = size.width;
  m.height = size.height;
  m.fx = K.at<double>(0, 0);
  m.fy = K.at<double>(1, 1);
  m.cx = K.at<double>(0, 2);
  m.cy = K.at<double>(1, 2);
  const cv::Mat d = D.reshape(1, 1);
  for (int i = 0; i < 5 && i < d.cols; ++i) m.dist[i] = d.at<double>(0, i);
  return m;
}

struct ZhangResult {
  CameraModel model;
  double rms = 0, rms_k3_zero = 0, rms_tangential_zero = 0;
  bool k3_free = false, tangential_free = true;
  std::vector<double> view_rms;
  std::vector<Pose> poses;
};

ZhangResult runZhang(const CameraViews& views, const std::vector<std::size_t>& used, const Board& board,
                     cv::Size size, const IntrinsicsOptions& opts) {
  const std::vector<cv::Point3f> obj = board.objectPoints();
  std::vector<std::vector<cv::Point3f>> objs(used.size(), obj);
  std::vector<Corners> imgs;
  for (std::size_t v : used) imgs.push_back(*views.corners[v]);
  cv::Mat K, D, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  const cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12);
  // Stage 1 without k3 (a robust start under strong distortion), stage 2 with all five coefficients.
  // Tangential distortion first: with p1 = p2 = 0, then free; kept free only when that lowers the RMS by
  // more than tangential_min_gain (boards that stay near the image centre barely tell p1, p2 from a shift of
  // the principal point, and a free p1, p2 then moves it by pixels).
  ZhangResult r;
  int tangential = 0;
  if (opts.tangential != IntrinsicsOptions::Tangential::kFree) {
    r.rms_tangential_zero = cv::calibrateCamera(objs, imgs, size, K, D, rvecs, tvecs, cv::noArray(), cv::noArray(),
                                                per_view, cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST, crit);
    tangential = cv::CALIB_ZERO_TANGENT_DIST;
  }
  if (opts.tangential != IntrinsicsOptions::Tangential::kZero) {
    cv::Mat K1 = K.clone(), D1 = D.clone(), per_view1;
    std::vector<cv::Mat> rvecs1, tvecs1;
    const int guess = tangential ? cv::CALIB_USE_INTRINSIC_GUESS : 0;
    const double rms1 = cv::calibrateCamera(objs, imgs, size, K1, D1, rvecs1, tvecs1, cv::noArray(), cv::noArray(),
                                            per_view1, cv::CALIB_FIX_K3 | guess, crit);
    if (!tangential) r.rms_tangential_zero = rms1;
    if (!tangential || rms1 < (1.0 - opts.tangential_min_gain) * r.rms_tangential_zero) {
      tangential = 0;
      K = K1;
      D = D1;
      per_view = per_view1;
      rvecs = rvecs1;
      tvecs = tvecs1;
    }
  }
  r.tangential_free = tangential == 0;
  r.rms_k3_zero = r.rms = cv::calibrateCamera(objs, imgs, size, K, D, rvecs, tvecs, cv::noArray(), cv::noArray(),
                                              per_view, cv::CALIB_FIX_K3 | cv::CALIB_USE_INTRINSIC_GUESS | tangential,
                                              crit);
  if (opts.k3 != IntrinsicsOptions::K3::kZero) {
    cv::Mat K2 = K.clone(), D2 = D.clone(), per_view2;
    std::vector<cv::Mat> rvecs2, tvecs2;
    const double rms2 = cv::calibrateCamera(objs, imgs, size, K2, D2, rvecs2, tvecs2, cv::noArray(), cv::noArray(),
                                            per_view2, cv::CALIB_USE_INTRINSIC_GUESS | tangential, crit);
    if (opts.k3 == IntrinsicsOptions::K3::kFree || rms2 < (1.0 - opts.k3_min_gain) * r.rms) {
      r.k3_free = true;
      r.rms = rms2;
      K = K2;
      D = D2;
      per_view = per_view2;
      rvecs = rvecs2;
      tvecs = tvecs2;
    }
  }
  r.model = modelFromCv(K, D, size);
  for (std::size_t k = 0; k < used.size(); ++k) {
    r.view_rms.push_back(per_view.at<double>(static_cast<int>(k)));
    r.poses.push_back(poseFromCv(rvecs[k], tvecs[k]));
  }
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

std::string reasonFor(const CameraCalibration& cal, std::size_t view) {
  for (const auto& d : cal.dropped)
    if (d.view == view) return d.reason;
  return "not used";
}

/// Angle (radians) of the rotation between two poses' rotations.
double rotationAngle(const Pose& a, const Pose& b) {
  double tr = 0;  // trace(R_aᵀ R_b)
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) tr += a.R[3 * k + i] * b.R[3 * k + i];
  return std::acos(std::clamp(0.5 * (tr - 1.0), -1.0, 1.0));
}

bool contains(const std::vector<std::size_t>& v, std::size_t x) { return std::find(v.begin(), v.end(), x) != v.end(); }

/// Reverses the corner order of view k (index into cal.views) of a calibration: turns its board pose.
void toggleHalfTurn(CameraCalibration& cal, std::size_t k, const Pose& half_turn) {
  const std::size_t view = cal.views[k];
  const auto it = std::find(cal.half_turned.begin(), cal.half_turned.end(), view);
  if (it == cal.half_turned.end()) {
    cal.half_turned.push_back(view);
    std::sort(cal.half_turned.begin(), cal.half_turned.end());
  } else {
    cal.half_turned.erase(it);
  }
  cal.board_poses[k] = cal.board_poses[k].compose(half_turn);
}

}  // namespace

Corners viewCorners(const CameraViews& views, const CameraCalibration& cal, std::size_t view) {
  Corners c = *views.corners.at(view);
  if (contains(cal.half_turned, view)) std::reverse(c.begin(), c.end());
  return c;
}

void alignHalfTurns(std::vector<CameraCalibration>& cals, std::size_t reference, const Board& board) {
  if (!board.halfTurnSymmetric() || reference >= cals.size()) return;
  const Pose H = board.halfTurn();
  const double tol = 3.0 * M_PI / 180.0;
  const CameraCalibration& ref = cals[reference];
  std::vector<std::optional<Pose>> ref_to(cals.size());  // the consensus reference → camera pose
  ref_to[reference] = Pose{};
  for (std::size_t c = 0; c < cals.size(); ++c) {
    if (c == reference) continue;
    CameraCalibration& cam = cals[c];
    // Both candidates per view both cameras used: as detected, and with the camera's order reversed.
    std::vector<std::size_t> common;  // indices into cam.views
    std::vector<std::array<Pose, 2>> cand;
    for (std::size_t k = 0; k < cam.views.size(); ++k) {
      const Pose* b_ref = ref.boardPose(cam.views[k]);
      if (!b_ref) continue;
      const Pose inv = b_ref->inverse();
      common.push_back(k);
      cand.push_back({cam.board_poses[k].compose(inv), cam.board_poses[k].compose(H).compose(inv)});
    }
    if (!common.empty()) {
      std::size_t best_count = 0;
      double best_sum = 0;
      Pose best;
      for (const auto& pair : cand)
        for (const Pose& x : pair) {
          std::size_t count = 0;
          double sum = 0;
          for (const auto& other : cand) {
            const double a = std::min(rotationAngle(x, other[0]), rotationAngle(x, other[1]));
            if (a < tol) ++count;
            sum += a;
          }
          if (count > best_count || (count == best_count && sum < best_sum)) {
            best_count = count;
            best_sum = sum;
            best = x;
          }
        }
      for (std::size_t i = 0; i < common.size(); ++i)
        if (rotationAngle(best, cand[i][1]) < rotationAngle(best, cand[i][0])) toggleHalfTurn(cam, common[i], H);
      ref_to[c] = best;
    }
    if (!ref_to[c]) continue;
    // Views the reference did not use: against the first camera before this one that used them.
    for (std::size_t k = 0; k < cam.views.size(); ++k) {
      const std::size_t v = cam.views[k];
      if (ref.boardPose(v)) continue;
      for (std::size_t a = 0; a < c; ++a) {
        if (a == reference || !ref_to[a]) continue;
        const Pose* b_a = cals[a].boardPose(v);
        if (!b_a) continue;
        const Pose predicted = ref_to[c]->compose(ref_to[a]->inverse()).compose(*b_a);
        if (rotationAngle(predicted, cam.board_poses[k].compose(H)) < rotationAngle(predicted, cam.board_poses[k]))
          toggleHalfTurn(cam, k, H);
        break;
      }
    }
  }
}

cv::Size CameraViews::imageSize() const {
  if (sizes.size() != labels.size() || corners.size() != labels.size())
    throw CalibrationError(cameraTag(*this) + ": inconsistent view lists (" + std::to_string(labels.size()) +
                           " labels, " + std::to_string(sizes.size()) + " sizes, " + std::to_string(corners.size()) +
                           " corner lists)");
  if (labels.empty()) throw CalibrationError(cameraTag(*this) + ": no images");
  for (std::size_t k = 1; k < sizes.size(); ++k)
    if (sizes[k] != sizes[0])
      throw CalibrationError(cameraTag(*this) + ": image sizes differ: " + labels[0] + " is " + sizeStr(sizes[0]) +
                             " but " + labels[k] + " is " + sizeStr(sizes[k]));
  return sizes[0];
}

const Pose* CameraCalibration::boardPose(std::size_t view) const {
  for (std::size_t k = 0; k < views.size(); ++k)
    if (views[k] == view) return &board_poses[k];
  return nullptr;
}

Pose poseFromCv(const cv::Mat& rotation, const cv::Mat& t) {
  cv::Mat R, tt;
  rotation.convertTo(R, CV_64F);
  t.convertTo(tt, CV_64F);
  if (R.total() == 3) cv::Rodrigues(R.reshape(1, 3), R);
  Pose p;
  for (int i = 0; i < 9; ++i) p.R[i] = R.at<double>(i / 3, i % 3);
  tt = tt.reshape(1, 3);
  for (int i = 0; i < 3; ++i) p.t[i] = tt.at<double>(i);
  return p;
}

cv::Matx33d cameraMatrix(const CameraModel& m) { return {m.fx, 0, m.cx, 0, m.fy, m.cy, 0, 0, 1}; }

cv::Mat distortion(const CameraModel& m) {
  return (cv::Mat_<double>(1, 5) << m.dist[0], m.dist[1], m.dist[2], m.dist[3], m.dist[4]);
}

CameraCalibration calibrateIntrinsics(const CameraViews& views, const Board& board, const IntrinsicsOptions& opts) {
  board.validate();
  const cv::Size size = views.imageSize();
  CameraCalibration cal;
  cal.name = views.name;
  std::vector<std::size_t> used, missing;
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (views.corners[v] && views.corners[v]->size() == static_cast<std::size_t>(board.corners.area())) {
      used.push_back(v);
    } else {
      missing.push_back(v);
      cal.dropped.push_back({v, "board not found"});
    }
  }
  const std::string board_str = sizeStr(board.corners);
  if (used.empty())
    throw CalibrationError(cameraTag(views) + ": the " + board_str + " board was not found in any of its " +
                           std::to_string(views.size()) + " images (" + listFiles(views, missing) + ")");
  const std::size_t min_views = std::max<std::size_t>(opts.min_views, 1);
  if (used.size() < min_views)
    throw CalibrationError(cameraTag(views) + ": only " + std::to_string(used.size()) + " usable view(s), need " +
                           std::to_string(min_views) + "; the board was found in " + listFiles(views, used) +
                           " but not in " + listFiles(views, missing));

  ZhangResult r = runZhang(views, used, board, size, opts);
  // Outlier views: drop the worst one while it exceeds the threshold, recalibrating in between.
  while (used.size() > min_views) {
    const double med = median(r.view_rms);
    const double threshold = std::max(opts.outlier_factor * med, opts.outlier_floor);
    const auto worst = std::max_element(r.view_rms.begin(), r.view_rms.end()) - r.view_rms.begin();
    if (r.view_rms[worst] <= threshold) break;
    char reason[160];
    std::snprintf(reason, sizeof reason, "outlier: RMS %.3g px > %g x median %.3g px", r.view_rms[worst],
                  opts.outlier_factor, med);
    cal.dropped.push_back({used[worst], reason});
    used.erase(used.begin() + worst);
    r = runZhang(views, used, board, size, opts);
  }
  std::sort(cal.dropped.begin(), cal.dropped.end(),
            [](const DroppedView& a, const DroppedView& b) { return a.view < b.view; });
  cal.model = r.model;
  cal.rms = r.rms;
  cal.views = used;
  cal.view_rms = r.view_rms;
  cal.board_poses = r.poses;
  cal.k3_free = r.k3_free;
  cal.rms_k3_zero = r.rms_k3_zero;
  cal.tangential_free = r.tangential_free;
  cal.rms_tangential_zero = r.rms_tangential_zero;
  return cal;
}

double reprojectionRms(const CameraModel& model, const Board& board, const std::vector<Pose>& board_poses,
                       const std::vector<Corners>& corners) {
  const std::vector<cv::Point3f> obj = board.objectPoints();
  const cv::Matx33d K = cameraMatrix(model);
  const cv::Mat D = distortion(model);
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < board_poses.size(); ++k) {
    const Pose& p = board_poses[k];
    const cv::Vec3d rvec(p.rvec().data()), tvec(p.t.data());
    std::vector<cv::Point2f> proj;
    cv::projectPoints(obj, rvec, tvec, K, D, proj);
    for (std::size_t i = 0; i < proj.size(); ++i) {
      const cv::Point2f d = proj[i] - corners[k][i];
      sum += d.dot(d);
    }
    n += proj.size();
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

double epipolarError(const CameraModel& a, const CameraModel& b, const Pose& a_to_b, const std::vector<Corners>& pa,
                     const std::vector<Corners>& pb) {
  const cv::Matx33d Ka = cameraMatrix(a), Kb = cameraMatrix(b);
  const cv::Matx33d R(a_to_b.R.data());
  const cv::Vec3d t(a_to_b.t.data());
  const cv::Matx33d tx(0, -t[2], t[1], t[2], 0, -t[0], -t[1], t[0], 0);
  const cv::Matx33d F = Kb.inv().t() * tx * R * Ka.inv();
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t v = 0; v < pa.size(); ++v) {
    // Corners undistorted into each camera's own pinhole image (new camera matrix = K).
    Corners ua, ub;
    cv::undistortPoints(pa[v], ua, Ka, distortion(a), cv::noArray(), Ka);
    cv::undistortPoints(pb[v], ub, Kb, distortion(b), cv::noArray(), Kb);
    std::vector<cv::Vec3f> lines_b, lines_a;  // epipolar lines in b of ua, in a of ub (a² + b² = 1)
    cv::computeCorrespondEpilines(ua, 1, F, lines_b);
    cv::computeCorrespondEpilines(ub, 2, F, lines_a);
    for (std::size_t i = 0; i < ua.size(); ++i) {
      sum += std::abs(ub[i].x * lines_b[i][0] + ub[i].y * lines_b[i][1] + lines_b[i][2]) +
             std::abs(ua[i].x * lines_a[i][0] + ua[i].y * lines_a[i][1] + lines_a[i][2]);
    }
    n += ua.size();
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

PairCalibration calibratePair(const CameraViews& ref_views, const CameraCalibration& ref, const CameraViews& cam_views,
                              const CameraCalibration& cam, const Board& board, std::size_t min_views) {
  PairCalibration pair;
  pair.reference = ref.name;
  pair.camera = cam.name;
  const std::size_t n = std::min(ref_views.size(), cam_views.size());
  for (std::size_t v = 0; v < n; ++v) {
    const bool in_ref = ref.boardPose(v) != nullptr, in_cam = cam.boardPose(v) != nullptr;
    if (in_ref && in_cam) pair.views.push_back(v);
    else if (in_ref) pair.skipped.push_back({v, cam.name + ": " + reasonFor(cam, v)});
    else if (in_cam) pair.skipped.push_back({v, ref.name + ": " + reasonFor(ref, v)});
    else pair.skipped.push_back({v, ref.name + ": " + reasonFor(ref, v) + "; " + cam.name + ": " + reasonFor(cam, v)});
  }
  if (pair.views.size() < std::max<std::size_t>(min_views, 1)) {
    std::string files;
    for (std::size_t v : pair.views) files += (files.empty() ? "" : ", ") + ref_views.labels[v] + " + " + cam_views.labels[v];
    throw CalibrationError("cameras '" + ref.name + "' and '" + cam.name + "': only " +
                           std::to_string(pair.views.size()) + " view(s) in which both see the board" +
                           (files.empty() ? "" : " (" + files + ")") + ", need " + std::to_string(min_views));
  }
  const std::vector<cv::Point3f> obj = board.objectPoints();
  std::vector<std::vector<cv::Point3f>> objs(pair.views.size(), obj);
  std::vector<Corners> pr, pc;
  for (std::size_t v : pair.views) {
    pr.push_back(viewCorners(ref_views, ref, v));
    pc.push_back(viewCorners(cam_views, cam, v));
  }
  cv::Mat K1(cameraMatrix(ref.model)), D1 = distortion(ref.model), K2(cameraMatrix(cam.model)),
      D2 = distortion(cam.model);
  cv::Mat R, T, E, F, per_view;
  const cv::Size size(ref.model.width, ref.model.height);
  pair.rms = cv::stereoCalibrate(objs, pr, pc, K1, D1, K2, D2, size, R, T, E, F, per_view, cv::CALIB_FIX_INTRINSIC,
                                 cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
  pair.pose = poseFromCv(R, T);
  for (int k = 0; k < per_view.rows; ++k) {
    const double e1 = per_view.at<double>(k, 0), e2 = per_view.at<double>(k, 1);
    pair.view_rms.push_back(std::sqrt(0.5 * (e1 * e1 + e2 * e2)));
  }
  pair.epipolar_error = epipolarError(ref.model, cam.model, pair.pose, pr, pc);
  return pair;
}

Rig buildRig(const RigCalibration& cal) {
  Rig rig;
  rig.tof_name = cal.cameras[cal.reference].name;
  rig.tof = cal.cameras[cal.reference].model;
  for (const auto& p : cal.pairs) {
    for (const auto& c : cal.cameras)
      if (c.name == p.camera) rig.cameras.push_back({c.name, c.model, p.pose});
  }
  return rig;
}

RigCalibration calibrateRig(const std::vector<CameraViews>& cameras, std::size_t reference, const Board& board,
                            const RigOptions& opts) {
  board.validate();
  if (cameras.size() < 2) throw CalibrationError("a rig needs at least two cameras, got " + std::to_string(cameras.size()));
  if (reference >= cameras.size()) throw CalibrationError("reference camera index out of range");
  for (const auto& c : cameras)
    if (c.size() != cameras[0].size())
      throw CalibrationError("cameras '" + cameras[0].name + "' and '" + c.name + "' have different numbers of views (" +
                             std::to_string(cameras[0].size()) + " and " + std::to_string(c.size()) +
                             "); views of the same index are simultaneous captures");
  RigCalibration cal;
  cal.reference = reference;
  for (const auto& c : cameras) cal.cameras.push_back(calibrateIntrinsics(c, board, opts.intrinsics));
  alignHalfTurns(cal.cameras, reference, board);
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (i == reference) continue;
    cal.pairs.push_back(calibratePair(cameras[reference], cal.cameras[reference], cameras[i], cal.cameras[i], board,
                                      opts.min_pair_views));
  }
  cal.rig = buildRig(cal);
  if (opts.joint) refineJointly(cal, cameras, board);
  cal.rig.validate("calibration result");
  return cal;
}

}  // namespace tricam::calib
