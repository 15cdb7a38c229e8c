// Uses the installed tricam package: fuses a synthetic frame and runs the PCL occlusion filter.
#include <cmath>
#include <cstdio>
#include <vector>

#include <tricam/cloud/cloud.h>
#include <tricam/filters/camera_occlusion.h>
#include <tricam/core/fusion.h>

int main() {
  tricam::Rig rig;
  rig.tof.width = 32;
  rig.tof.height = 8;
  rig.tof.fx = rig.tof.fy = 40;
  rig.tof.cx = 15.5;
  rig.tof.cy = 3.5;
  tricam::ColorCamera left;
  left.name = "left";
  left.model = rig.tof;
  left.pose.t = {0.1, 0, 0};  // centre at x = -0.1
  rig.cameras = {left};
  pcl::PointCloud<pcl::PointXYZRGBA> cloud(32, 8);
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 32; ++c) {
      const float z = (c >= 10 && c < 14) ? 1.0f : 2.0f;  // a strip in front of a wall
      auto& p = cloud.at(c, r);
      p.x = (c - 15.5f) * z / 40;
      p.y = (r - 3.5f) * z / 40;
      p.z = z;
    }
  tricam::Fuser fuser(rig);
  tricam::FusedFrame frame;
  fuser.allocate(frame);
  std::vector<unsigned char> img(32 * 8 * 3, 200);
  tricam::ImageView view{img.data(), 32, 8, 3, 32 * 3};
  fuser.fuse(tricam::xyzView(cloud), {view}, frame);
  tricam::OrderConstraintOcclusion<pcl::PointXYZRGBA> filter(true);
  filter.setInputCloud(cloud.makeShared());
  filter.setCamera(rig.cameras[0].model, rig.cameras[0].pose, rig.tof.fx);
  pcl::Indices kept;
  filter.filter(kept);
  std::size_t occluded = 0;
  for (auto o : frame.occluded) occluded += o != 0;
  std::printf("kept %zu, removed %zu, fuser occluded %zu\n", kept.size(), filter.getRemovedIndices()->size(), occluded);
  return (occluded > 0 && filter.getRemovedIndices()->size() >= occluded) ? 0 : 1;
}
