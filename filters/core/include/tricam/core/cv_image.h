// tricam — an OpenCV image as the plain-buffer kernels take it (header-only; OpenCV's core only).
#pragma once
#include <opencv2/core.hpp>

#include <tricam/core/mapping.h>

namespace tricam {

/// No copy; an empty Mat gives data == nullptr (a camera absent from the frame).
inline ImageView imageView(const cv::Mat& m) {
  ImageView v;
  if (m.empty()) return v;
  v.data = m.data;
  v.width = m.cols;
  v.height = m.rows;
  v.channels = m.channels();
  v.step = m.step;
  return v;
}

}  // namespace tricam
