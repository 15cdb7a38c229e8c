// Writes the seed archives of the recording and view_cloud fuzz targets into OUT_DIR: recordings of a tiny
// rig (12×8 ToF, two 16×12 colour cameras) written by RecordingWriter, packed as fuzz_input.h describes.
// The YAML, mesh and PCD seeds are the project's own files, copied as they are.
//   usage: tricam-fuzz-make-seeds OUT_DIR
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <tricam/cloud/point_types.h>
#include <tricam/devices/recording.h>

#include "fuzz_input.h"

namespace fs = std::filesystem;
using namespace tricam;

namespace {

Rig tinyRig() {
  Rig rig;
  rig.tof = CameraModel{12, 8, 10.0, 10.0, 6.0, 4.0, {-0.1, 0.01, 0, 0, 0}};
  for (int c = 0; c < 2; ++c) {
    ColorCamera cam;
    cam.name = c == 0 ? "left" : "right";
    cam.model = CameraModel{16, 12, 14.0, 14.0, 8.0, 6.0, {0, 0, 0, 0, 0}};
    cam.pose.t = {c == 0 ? 0.1 : -0.1, 0.0, 0.0};
    rig.cameras.push_back(cam);
  }
  return rig;
}

RawFrameSet frameSet(const Rig& rig, std::uint64_t k, bool right) {
  RawFrameSet s;
  s.index = k;
  s.tof_timestamp = 0.05 * static_cast<double>(k);
  auto tof = std::make_shared<TofImage>();
  tof->resize(rig.tof.width, rig.tof.height);
  for (int v = 0; v < rig.tof.height; ++v)
    for (int u = 0; u < rig.tof.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * rig.tof.width + u;
      const float z = 1.0f + 0.05f * static_cast<float>(u) + 0.1f * static_cast<float>(k);
      tof->z[i] = z;
      tof->x[i] = (static_cast<float>(u) - 6.0f) / 10.0f * z;
      tof->y[i] = (static_cast<float>(v) - 4.0f) / 10.0f * z;
      tof->distance[i] = static_cast<std::uint16_t>(std::lround(z / 5.0 * 16383.0));
      tof->amplitude[i] = static_cast<std::uint16_t>((200 + 10 * u) << 2);
      tof->confidence[i] = static_cast<std::uint16_t>(1000 + v);
    }
  s.tof = tof;
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    const bool present = c == 0 || right;
    if (!present) {
      s.images.push_back(nullptr);
      s.image_timestamps.push_back(std::nan(""));
      continue;
    }
    cv::Mat img(rig.cameras[c].model.height, rig.cameras[c].model.width, CV_8UC3);
    for (int v = 0; v < img.rows; ++v)
      for (int u = 0; u < img.cols; ++u)
        img.at<cv::Vec3b>(v, u) = cv::Vec3b(static_cast<uchar>(16 * u), static_cast<uchar>(20 * v),
                                            static_cast<uchar>(80 * c + 40 * k));
    s.images.push_back(std::make_shared<const cv::Mat>(img));
    s.image_timestamps.push_back(s.tof_timestamp + 0.001);
  }
  return s;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Packs every file of `dir` (sorted by name: rig.yaml and index.csv come after the frames' files, which is
/// fine, the reader does not care about order) plus `extra` sections.
std::string packDir(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& extra = {}) {
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<fs::path> paths;
  for (const auto& e : fs::directory_iterator(dir)) paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  for (const auto& p : paths) files.emplace_back(p.filename().string(), slurp(p));
  files.insert(files.end(), extra.begin(), extra.end());
  return fuzz::pack(files);
}

void writeSeed(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
  std::cout << path.string() << ": " << bytes.size() << " bytes\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: tricam-fuzz-make-seeds OUT_DIR\n";
    return 2;
  }
  const fs::path out(argv[1]);
  const fs::path work = fs::temp_directory_path() / ("tricam-fuzz-seeds-" + std::to_string(::getpid()));
  fs::remove_all(work);
  const Rig rig = tinyRig();
  {
    RecordingWriter w((work / "two").string(), rig);
    w.write(frameSet(rig, 0, true));
    w.write(frameSet(rig, 1, false));  // the right camera delivered nothing for this set
  }
  {
    RecordingWriter w((work / "one").string(), rig);
    w.write(frameSet(rig, 0, true));
  }
  writeSeed(out / "recording" / "two_sets", packDir(work / "two"));
  writeSeed(out / "recording" / "one_set", packDir(work / "one"));
  writeSeed(out / "view_cloud" / "recording_frame1", packDir(work / "two", {{"frame-arg", "#1"}}));
  writeSeed(out / "view_cloud" / "recording_default", packDir(work / "one"));
  // PCD seeds: organized tricam::PointFused (binary) and PointXYZRGBA (binary compressed), an ASCII xyz cloud.
  pcl::PointCloud<PointFused> fused(4, 3);
  pcl::PointCloud<pcl::PointXYZRGBA> rgba(4, 3);
  for (std::size_t i = 0; i < fused.size(); ++i) {
    PointFused& p = fused[i];
    p.x = 0.1f * static_cast<float>(i % 4);
    p.y = 0.1f * static_cast<float>(i / 4);
    p.z = 1.0f + 0.01f * static_cast<float>(i);
    p.rgba = 0xff000000u | static_cast<std::uint32_t>(i * 0x102030u);
    p.visible = static_cast<float>(i % 4);
    p.occluded = static_cast<float>((i + 1) % 4);
    p.source = static_cast<float>(i % 3) - 1.0f;
    p.amplitude = 100.0f + static_cast<float>(i);
    p.confidence = 0.5f;
    p.mixed = static_cast<float>(i == 5);
    rgba[i].x = p.x, rgba[i].y = p.y, rgba[i].z = p.z, rgba[i].rgba = p.rgba;
  }
  fused[7].x = fused[7].y = fused[7].z = std::nanf("");
  fs::create_directories(work / "pcd");
  pcl::io::savePCDFileBinary((work / "pcd" / "fused.pcd").string(), fused);
  pcl::io::savePCDFileBinaryCompressed((work / "pcd" / "rgba.pcd").string(), rgba);
  pcl::PointCloud<pcl::PointXYZ> xyz;
  for (int i = 0; i < 5; ++i) xyz.push_back(pcl::PointXYZ(0.1f * i, -0.2f * i, 2.0f));
  pcl::io::savePCDFileASCII((work / "pcd" / "xyz.pcd").string(), xyz);
  for (const char* name : {"fused", "rgba", "xyz"})
    writeSeed(out / "view_cloud" / (std::string(name) + "_pcd"), slurp(work / "pcd" / (std::string(name) + ".pcd")));
  fs::remove_all(work);
  return 0;
}
