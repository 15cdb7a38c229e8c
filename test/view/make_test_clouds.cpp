// tricam-view-test-clouds DIR: writes the fixture files of the tricam-view CLI tests into DIR.
// tricam-view-test-clouds --big N FILE: writes an unorganized PointFused cloud of N points (the 10 M check).
#include <cstdlib>
#include <iostream>
#include <random>

#include "test_clouds.h"

using namespace tricam::view::test;

namespace {

int writeFixtures(const std::string& dir) {
  pcl::io::savePCDFileBinary(dir + "/bands.pcd", bandCloud());
  pcl::PointCloud<pcl::PointXYZRGBA> rgba;
  rgba.push_back(pointAtPixel(88, 72, 2.0, 255, 0, 0));
  rgba.push_back(pointAtPixel(40, 30, 1.0, 0, 255, 0));
  pcl::io::savePCDFileASCII(dir + "/xyzrgba.pcd", rgba);
  pcl::PointCloud<pcl::Intensity> noxyz;
  noxyz.push_back(pcl::Intensity());
  pcl::io::savePCDFileASCII(dir + "/noxyz.pcd", noxyz);
  pcl::PointCloud<pcl::PointXYZ> nan;
  nan.push_back(pcl::PointXYZ(kNaN, kNaN, kNaN));
  nan.push_back(pcl::PointXYZ(kNaN, 0, 1));
  nan.is_dense = false;
  pcl::io::savePCDFileASCII(dir + "/allnan.pcd", nan);
  writeEmptyPcd(dir + "/empty.pcd");
  writeText(dir + "/garbage.pcd", "this is not a point cloud\n");
  return 0;
}

int writeBig(long n, const std::string& path) {
  pcl::PointCloud<tricam::PointFused> c;
  c.resize(static_cast<std::size_t>(n));
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> d(-1.0f, 1.0f);
  for (auto& p : c.points) {  // a noisy sphere shell of radius 2 around (0, 0, 4), all categories mixed
    const float x = d(rng), y = d(rng), z = d(rng), r = std::sqrt(x * x + y * y + z * z) + 1e-6f;
    p.x = 2 * x / r;
    p.y = 2 * y / r;
    p.z = 4 + 2 * z / r;
    const Masks m = masksOfBand(static_cast<int>(rng() % 6));
    p.visible = m.visible;
    p.occluded = m.occluded;
    p.source = m.source;
    p.rgba = 0xff000000u | (rng() & 0xffffffu);
    p.amplitude = p.confidence = 1;
  }
  c.width = static_cast<std::uint32_t>(n);
  c.height = 1;
  return pcl::io::savePCDFileBinary(path, c) == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2) return writeFixtures(argv[1]);
  if (argc == 4 && std::string(argv[1]) == "--big") return writeBig(std::atol(argv[2]), argv[3]);
  std::cerr << "usage: tricam-view-test-clouds DIR | --big N FILE\n";
  return 2;
}
