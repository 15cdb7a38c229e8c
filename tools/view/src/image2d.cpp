#include <tricam/view/image2d.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace tricam::view {

namespace {

cv::Scalar bgr(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

/// White text on dark backgrounds, black on light ones.
cv::Scalar textColour(Rgb bg) {
  const double luma = 0.299 * bg.r + 0.587 * bg.g + 0.114 * bg.b;
  return luma > 128 ? cv::Scalar(0, 0, 0) : cv::Scalar(255, 255, 255);
}

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.5;
constexpr int kSwatch = 14, kRowHeight = 24, kPad = 8, kBarWidth = 256;

int textWidth(const std::string& s) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, kFontScale, 1, &baseline).width;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

/// Places the legend items left to right, wrapping at `width`; returns the strip height. When `img` is given,
/// draws them into it with the strip's top at y0.
int layoutLegend(const Legend& legend, int width, Rgb background, cv::Mat* img, int y0) {
  const cv::Scalar ink = textColour(background);
  int x = kPad, y = kPad;
  auto place = [&](int w) {
    if (x > kPad && x + w > width - kPad) {
      x = kPad;
      y += kRowHeight;
    }
    const int at = x;
    x += w + 2 * kPad;
    return at;
  };
  for (const auto& [label, colour] : legend.entries) {
    const int at = place(kSwatch + 6 + textWidth(label));
    if (img) {
      cv::rectangle(*img, cv::Rect(at, y0 + y, kSwatch, kSwatch), bgr(colour), cv::FILLED);
      cv::putText(*img, label, cv::Point(at + kSwatch + 6, y0 + y + kSwatch - 2), kFont, kFontScale, ink, 1,
                  cv::LINE_AA);
    }
  }
  if (legend.bar) {
    // [label] [min] [bar] [max] on one row; on narrow images the label gets a row of its own.
    const std::string lo = number(legend.min), hi = number(legend.max);
    const int label_w = textWidth(legend.bar_label) + 6, ends_w = textWidth(lo) + 6 + 6 + textWidth(hi);
    const int room = width - 2 * kPad;
    const bool own_row = label_w + ends_w + kBarWidth > room;
    const int bar_w = std::max(16, std::min(kBarWidth, room - ends_w - (own_row ? 0 : label_w)));
    int at = place(own_row ? room : label_w + ends_w + bar_w);
    const int row0 = y;
    if (own_row) y += kRowHeight;
    if (img) {
      cv::putText(*img, legend.bar_label, cv::Point(at, y0 + row0 + kSwatch - 2), kFont, kFontScale, ink, 1,
                  cv::LINE_AA);
      if (!own_row) at += label_w;
      const int base = y0 + y + kSwatch - 2;
      cv::putText(*img, lo, cv::Point(at, base), kFont, kFontScale, ink, 1, cv::LINE_AA);
      at += textWidth(lo) + 6;
      for (int k = 0; k < bar_w; ++k)
        cv::line(*img, cv::Point(at + k, y0 + y), cv::Point(at + k, y0 + y + kSwatch - 1),
                 bgr(colormap(k / double(bar_w - 1))));
      at += bar_w + 6;
      cv::putText(*img, hi, cv::Point(at, base), kFont, kFontScale, ink, 1, cv::LINE_AA);
    }
  }
  return y + kRowHeight;
}

}  // namespace

cv::Mat gridImage(const Cloud& cloud, const std::vector<Rgb>& colours, Rgb background, int scale) {
  if (!cloud.organized())
    throw InputError(cloud.path + ": not an organized cloud (height " + std::to_string(cloud.height) +
                     "); --view grid needs one (e.g. 176 x 144)");
  if (scale < 1) throw std::invalid_argument("gridImage: scale must be >= 1");
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  cv::Mat img(h * scale, w * scale, CV_8UC3);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const bool finite = std::isfinite(cloud.x[i]) && std::isfinite(cloud.y[i]) && std::isfinite(cloud.z[i]);
      const Rgb c = finite ? colours[i] : background;
      for (int dv = 0; dv < scale; ++dv) {
        auto* row = img.ptr<cv::Vec3b>(v * scale + dv);
        for (int du = 0; du < scale; ++du) row[u * scale + du] = cv::Vec3b(c.b, c.g, c.r);
      }
    }
  }
  return img;
}

cv::Mat compose(const std::vector<cv::Mat>& panels, const std::vector<std::string>& titles, const Legend& legend,
                Rgb background, Layout* layout_out) {
  if (panels.empty()) throw std::invalid_argument("compose: no panels");
  if (!titles.empty() && titles.size() != panels.size())
    throw std::invalid_argument("compose: one title per panel expected");
  Layout l;
  for (const auto& p : panels) {
    l.panel_width = std::max(l.panel_width, p.cols);
    l.panel_height = std::max(l.panel_height, p.rows);
  }
  l.title_height = titles.empty() ? 0 : kTitleHeight;
  l.width = l.panel_width * static_cast<int>(panels.size());
  l.legend_height = legend.empty() ? 0 : layoutLegend(legend, l.width, background, nullptr, 0);
  l.height = l.title_height + l.panel_height + l.legend_height;

  cv::Mat img(l.height, l.width, CV_8UC3, bgr(background));
  const cv::Scalar ink = textColour(background);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const int x0 = static_cast<int>(k) * l.panel_width;
    panels[k].copyTo(img(cv::Rect(x0, l.title_height, panels[k].cols, panels[k].rows)));
    if (!titles.empty()) {
      const int tw = textWidth(titles[k]);
      cv::putText(img, titles[k], cv::Point(x0 + std::max(2, (l.panel_width - tw) / 2), kTitleHeight - 9), kFont,
                  0.6, ink, 1, cv::LINE_AA);
    }
  }
  if (l.legend_height > 0) layoutLegend(legend, l.width, background, &img, l.title_height + l.panel_height);
  if (layout_out) *layout_out = l;
  return img;
}

Rgb pixelAt(const cv::Mat& img, int x, int y) {
  const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
  return {p[2], p[1], p[0]};
}

}  // namespace tricam::view
