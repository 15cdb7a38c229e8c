// A PCL application that knows tricam only through find_package(tricam) and talks to it only through
// pcl::Grabber*: fused 176x144 clouds from the virtual rig and from a recording (argv[1]).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include <pcl/io/grabber.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <tricam/grabber/grabber.h>

static int run(std::unique_ptr<pcl::Grabber> g, int want) {
  std::atomic<int> n{0}, ok{0};
  std::function<void(const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr&)> cb =
      [&](const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr& c) {
        ++n;
        if (c->width == 176 && c->height == 144 && !c->is_dense) ++ok;
      };
  g->registerCallback(cb);
  g->start();
  for (int k = 0; k < 6000 && n < want; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  g->stop();
  std::printf("%s: %d clouds, %d of 176x144\n", g->getName().c_str(), n.load(), ok.load());
  return ok >= want ? 0 : 1;
}

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  int rc = run(std::make_unique<tricam::TricamGrabber>("virtual:?realtime=0&frames=2"), 2);
  rc |= run(std::make_unique<tricam::TricamGrabber>(std::string("playback:") + argv[1]), 2);
  return rc;
}
