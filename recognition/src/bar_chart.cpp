// tricam — a grouped bar chart PNG with interval whiskers and reference marks (OpenCV drawing, no X).
#include <tricam/recognition/experiment.h>

#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace tricam::recognition {

void writeBarChart(const std::string& path, const std::string& title, const std::vector<std::string>& groups,
                   const std::vector<BarSeries>& series, const std::vector<double>& reference,
                   const std::string& reference_label) {
  const int W = 860, H = 520, L = 70, R = 20, T = 60, B = 80;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grey(215, 215, 215);
  auto py = [&](double y) { return static_cast<int>(std::lround(H - B - y * (H - T - B))); };
  auto colour = [](unsigned rgb) { return cv::Scalar(rgb & 0xff, (rgb >> 8) & 0xff, (rgb >> 16) & 0xff); };
  for (int k = 0; k <= 10; ++k) {
    cv::line(img, cv::Point(L, py(k / 10.0)), cv::Point(W - R, py(k / 10.0)), grey, 1);
    char buf[16];
    std::snprintf(buf, sizeof buf, "%d%%", k * 10);
    cv::putText(img, buf, cv::Point(L - 48, py(k / 10.0) + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  cv::rectangle(img, cv::Point(L, T), cv::Point(W - R, H - B), black, 1);
  cv::putText(img, title, cv::Point(L, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  const int ng = static_cast<int>(groups.size()), ns = static_cast<int>(series.size());
  const double gw = static_cast<double>(W - L - R) / std::max(1, ng), bw = gw * 0.75 / std::max(1, ns);
  for (int g = 0; g < ng; ++g) {
    const double x0 = L + g * gw + gw * 0.125;
    for (int s = 0; s < ns; ++s) {
      const BarSeries& S = series[s];
      if (g >= static_cast<int>(S.value.size())) continue;
      const int xa = static_cast<int>(x0 + s * bw + 2), xb = static_cast<int>(x0 + (s + 1) * bw - 2);
      cv::rectangle(img, cv::Point(xa, py(S.value[g])), cv::Point(xb, py(0)), colour(S.rgb), cv::FILLED);
      char buf[16];
      std::snprintf(buf, sizeof buf, "%.1f", 100 * S.value[g]);
      cv::putText(img, buf, cv::Point(xa, py(S.value[g]) - 6), cv::FONT_HERSHEY_SIMPLEX, 0.42, black, 1, cv::LINE_AA);
      if (g < static_cast<int>(S.lo.size()) && g < static_cast<int>(S.hi.size())) {
        const int xm = (xa + xb) / 2;
        cv::line(img, cv::Point(xm, py(S.lo[g])), cv::Point(xm, py(S.hi[g])), black, 1, cv::LINE_AA);
        cv::line(img, cv::Point(xm - 5, py(S.lo[g])), cv::Point(xm + 5, py(S.lo[g])), black, 1);
        cv::line(img, cv::Point(xm - 5, py(S.hi[g])), cv::Point(xm + 5, py(S.hi[g])), black, 1);
      }
    }
    if (g < static_cast<int>(reference.size()) && std::isfinite(reference[g])) {
      for (int x = static_cast<int>(x0); x < static_cast<int>(x0 + ns * bw); x += 10)
        cv::line(img, cv::Point(x, py(reference[g])), cv::Point(x + 5, py(reference[g])), cv::Scalar(0, 0, 200), 2);
    }
    cv::putText(img, groups[g], cv::Point(static_cast<int>(x0), H - B + 22), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
                cv::LINE_AA);
  }
  int lx = L;
  for (const auto& S : series) {
    cv::rectangle(img, cv::Point(lx, H - 30), cv::Point(lx + 18, H - 16), colour(S.rgb), cv::FILLED);
    cv::putText(img, S.label, cv::Point(lx + 24, H - 18), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    lx += 30 + 8 * static_cast<int>(S.label.size());
  }
  if (!reference_label.empty()) {
    cv::line(img, cv::Point(lx, H - 23), cv::Point(lx + 18, H - 23), cv::Scalar(0, 0, 200), 2);
    cv::putText(img, reference_label, cv::Point(lx + 24, H - 18), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": cannot write the bar chart");
}

}  // namespace tricam::recognition
