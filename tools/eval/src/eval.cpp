#include <tricam/eval/eval.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include <tricam/core/visibility.h>

namespace tricam {

namespace {

cv::Mat readGrey(const std::string& path, int width = 0, int height = 0) {
  if (!std::ifstream(path)) throw std::runtime_error(path + ": cannot read the image (no such file)");
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw std::runtime_error(path + ": cannot read the image (expected an 8-bit PNG)");
  if (m.depth() != CV_8U) throw std::runtime_error(path + ": expected 8-bit values");
  if (m.channels() == 3) cv::extractChannel(m, m, 0);
  if (m.channels() != 1) throw std::runtime_error(path + ": expected a single-channel image");
  if (width && (m.cols != width || m.rows != height))
    throw std::runtime_error(path + ": is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                             ", expected " + std::to_string(width) + "x" + std::to_string(height) +
                             " like disparity_left.png");
  return m;
}

}  // namespace

MiddleburyScene loadMiddlebury(const std::string& dir, double scale) {
  if (!(scale > 0) || !std::isfinite(scale))
    throw std::invalid_argument("--scale: expected a positive disparity scale (tsukuba 16, venus 8, teddy 4)");
  MiddleburyScene s;
  const std::string base = dir.empty() || dir.back() == '/' ? dir : dir + "/";
  s.name = dir;
  while (!s.name.empty() && s.name.back() == '/') s.name.pop_back();
  if (auto p = s.name.find_last_of('/'); p != std::string::npos) s.name = s.name.substr(p + 1);
  const cv::Mat disp = readGrey(base + "disparity_left.png");
  s.width = disp.cols;
  s.height = disp.rows;
  const cv::Mat all = readGrey(base + "mask_all.png", s.width, s.height);
  const cv::Mat nonocc = readGrey(base + "mask_nonocc.png", s.width, s.height);
  const std::size_t n = static_cast<std::size_t>(s.width) * s.height;
  s.disparity.resize(n);
  s.evaluated.resize(n);
  s.occluded.resize(n);
  s.off_image.resize(n);
  s.x.resize(n);
  s.y.resize(n);
  s.z.resize(n);

  // Identical pinholes f, colour camera centre at +B on the x axis: u_c = f (X − B)/Z + c = x − f B / Z,
  // so Z = f B / d reproduces x_right = x_left − d.
  const double f = s.width, B = 0.1, cx = (s.width - 1) / 2.0, cy = (s.height - 1) / 2.0;
  CameraModel cam;
  cam.width = s.width;
  cam.height = s.height;
  cam.fx = cam.fy = f;
  cam.cx = cx;
  cam.cy = cy;
  s.rig.tof = cam;
  s.rig.tof_name = "left";
  ColorCamera right;
  right.name = "right";
  right.model = cam;
  right.pose.t = {-B, 0, 0};
  s.rig.cameras = {right};

  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < s.height; ++r)
    for (int c = 0; c < s.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * s.width + c;
      const double d = disp.at<std::uint8_t>(r, c) / scale;
      s.disparity[i] = static_cast<float>(d);
      s.evaluated[i] = all.at<std::uint8_t>(r, c) == 255;
      s.occluded[i] = s.evaluated[i] && nonocc.at<std::uint8_t>(r, c) == 0;
      s.off_image[i] = s.occluded[i] && c - d < 0;
      if (d > 0) {
        const double Z = f * B / d;
        s.x[i] = static_cast<float>((c - cx) * Z / f);
        s.y[i] = static_cast<float>((r - cy) * Z / f);
        s.z[i] = static_cast<float>(Z);
      } else {
        s.x[i] = s.y[i] = s.z[i] = nan;
      }
    }
  return s;
}

std::size_t injectNearOutliers(MiddleburyScene& s, double fraction, unsigned seed) {
  if (!(fraction >= 0.0 && fraction <= 0.5)) throw std::invalid_argument("--outliers: expected a fraction in [0, 0.5]");
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), factor(2.0, 4.0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < s.z.size(); ++i) {
    if (!(s.z[i] > 0) || u01(rng) >= fraction) continue;
    const float f = static_cast<float>(factor(rng));
    s.x[i] /= f;
    s.y[i] /= f;
    s.z[i] /= f;
    ++count;
  }
  return count;
}

std::vector<std::uint8_t> occluderEdgeTies(const MiddleburyScene& s, EdgeTieStats* stats) {
  std::vector<std::uint8_t> tie(static_cast<std::size_t>(s.width) * s.height, 0);
  EdgeTieStats st;
  for (int r = 0; r < s.height; ++r)
    for (int c = 1; c < s.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * s.width + c;
      if (!s.evaluated[i] || s.off_image[i]) continue;
      const float d = s.disparity[i], behind = s.disparity[i - 1];
      if (!(d > 0.0f) || !(behind > 0.0f) || !(d - behind > 1.0f)) continue;
      // The disparities are exact multiples of 1/scale, so the match's fraction is exactly ½ or not.
      const float x = static_cast<float>(c) - d;
      const bool is_tie = x - std::floor(x) == 0.5f;
      tie[i] = is_tie;
      (is_tie ? st.ties : st.others) += 1;
      (is_tie ? st.ties_occluded : st.others_occluded) += s.occluded[i];
    }
  if (stats) *stats = st;
  return tie;
}

MiddleburyResult evaluateMiddlebury(const MiddleburyScene& s, const OcclusionParams& params) {
  validate(params);
  CameraVisibility view(s.rig.cameras[0].model, s.rig.cameras[0].pose, s.rig.tof.fx);
  const XyzView xyz = planarXyz(s.x.data(), s.y.data(), s.z.data(), s.width, s.height);
  view.compute(xyz, params, params.method != OcclusionMethod::kNone);
  const auto& st = view.status();
  const std::vector<std::uint8_t> tie = occluderEdgeTies(s);
  MiddleburyResult res;
  for (std::size_t i = 0; i < st.size(); ++i) {
    if (!s.evaluated[i]) continue;
    const bool occ = st[i] == kOccluded, out = st[i] == kOutside;
    res.not_visible.add(s.occluded[i], occ || out);
    res.off_image.add(s.off_image[i], out);
    if (s.off_image[i]) continue;
    res.occlusion.add(s.occluded[i], occ);
    if (!tie[i]) res.occlusion_without_ties.add(s.occluded[i], occ);
  }
  return res;
}

MiddleburyComparison compareOnMiddlebury(const MiddleburyScene& scene, const OcclusionParams& selected) {
  MiddleburyComparison c;
  c.selected = evaluateMiddlebury(scene, selected);
  OcclusionParams paper;
  paper.method = OcclusionMethod::kPaper;
  OcclusionParams improved = selected;
  improved.method = OcclusionMethod::kImproved;
  for (int k = 0; k <= 10; ++k) {
    c.alphas.push_back(k / 10.0);
    paper.alpha = improved.alpha = static_cast<float>(k / 10.0);
    c.sweep_paper.push_back(evaluateMiddlebury(scene, paper));
    c.sweep_improved.push_back(evaluateMiddlebury(scene, improved));
  }
  OcclusionParams zbuf;
  zbuf.method = OcclusionMethod::kZBuffer;
  c.zbuffer = evaluateMiddlebury(scene, zbuf);
  OcclusionParams none;
  none.method = OcclusionMethod::kNone;
  c.none = evaluateMiddlebury(scene, none);
  return c;
}

}  // namespace tricam
