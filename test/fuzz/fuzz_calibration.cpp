// Fuzz target: tricam-calibrate's inputs other than the recording (which fuzz_recording covers): the board
// ("COLSxROWS" and the square size) and the "NAME=GLOB" image lists, then corner detection on the images.
// The input's text before its first archive section (fuzz_input.h) holds one value per line: the board, the
// square size, then image-list specs. Each archive section is an image file, decoded as tricam-calibrate does
// (8-bit grey) and searched for the board's corners.
#include <opencv2/imgcodecs.hpp>

#include <tricam/calibrate/calibration.h>

#include "fuzz_input.h"

namespace {
std::vector<std::string> lines(std::string_view text) {
  std::vector<std::string> out;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    out.emplace_back(text.substr(pos, eol - pos));
    pos = eol + 1;
  }
  return out;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tricam;
  const std::string_view in = fuzz::bytesOf(data, size);
  const std::size_t first = in.rfind(fuzz::kSection, 0) == 0 ? 0 : in.find(std::string("\n").append(fuzz::kSection));
  const std::vector<std::string> text = lines(in.substr(0, first));
  fuzz::expectCleanErrors(fuzz::bytesOf(data, size), [&] {
    if (text.size() < 2) return;
    char* end = nullptr;
    const double square = std::strtod(text[1].c_str(), &end);
    const calib::Board board = calib::parseBoard(text[0], square);
    for (std::size_t i = 2; i < text.size(); ++i) calib::parseImageListSpec(text[i]);
    if (first == std::string_view::npos) return;
    for (const auto& [name, bytes] : fuzz::unpack(in.substr(first + (first ? 1 : 0)))) {
      if (bytes.empty()) continue;  // tricam-calibrate reads files; an empty one decodes to an empty image
      const cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
      const cv::Mat img = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
      // Corner search time grows with the image; keep each input within the 1 s budget. The classic detector
      // without upsampling runs tricam's own steps (subpixel window, canonical order) on what OpenCV finds;
      // the exhaustive sector-based search takes seconds even on a clean 80×60 board.
      if (img.empty() || img.total() > 100 * 80) continue;
      calib::DetectionOptions opts;
      opts.method = calib::DetectionOptions::Method::kClassic;
      opts.upsample_below = 0;
      calib::detectCorners(img, board, opts);
    }
  });
  return 0;
}
