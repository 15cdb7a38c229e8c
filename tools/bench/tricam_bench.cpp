// tricam-bench — one fused frame (projection into two distorted colour cameras, occlusion detection for
// both, compensation, organized PCL output) against the two ways a user would otherwise do the same job
// with OpenCV: cv::projectPoints + a z-buffer per camera, and cv::rgbd::registerDepth per camera.
//
//   build/bin/tricam-bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Everything outside the `for (auto _ : state)` loops (scene, rig, images, output buffers) is built once.
// OpenCV runs single-threaded (cv::setNumThreads(0)) so that all three benchmarks use one thread.
//
// Counters:
//   allocs_per_frame  heap allocations (malloc/calloc/realloc/memalign family, which operator new uses)
//                     made by the measured calls, averaged over the iterations. BM_Fuse must report 0.
//   coloured          points that got a colour in the last frame
//   occl_L, occl_R    points that project into the left (right) image but were judged hidden there
//   items_per_second  ToF points per second (BM_Stage*: point-camera pairs)
//
// BM_Detect/<method> times one detector on both cameras' precomputed projections of the same frame.
// BM_StageProject, BM_StageDetect and BM_StageCloud time parts of BM_Fuse on their own (projection into both
// cameras, the default detector on both, toPointCloud); what BM_Fuse takes beyond their sum is the colour
// passes. Run only the comparison with --benchmark_filter='BM_Fuse|BM_Baseline'.
//
// Two probes of the machine, to tell whether two runs' absolute times are comparable (on a shared VM they
// are often not): BM_CoreClock (x86-64) times a chain of dependent integer adds, one per cycle on any current
// x86 core, so its adds_per_second is the core's clock (lscpu shows only the TSC rate); BM_L3Read reads a
// 6 MB buffer, one load per cache line, so its bytes_per_second is what the L3 delivers to this core, which
// other tenants share. BM_Fuse streams its colour images through L3 and follows BM_L3Read.

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/rgbd.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <tricam/cloud/cloud.h>
#include <tricam/core/fusion.h>
#include <tricam/core/rig.h>

// ---------------------------------------------------------------------------------------------------------
// Heap allocation counter. The process-wide allocator entry points are replaced by thin forwarders to
// glibc's own implementation (__libc_*), so every allocation — operator new (libstdc++ implements it with
// malloc), std::vector, cv::Mat (fastMalloc → posix_memalign), Eigen's aligned allocator (malloc) — is seen.
// Counting is switched on per thread only around the measured calls.
// ---------------------------------------------------------------------------------------------------------
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
thread_local bool t_counting = false;
thread_local long t_allocs = 0;
inline void noteAlloc() {
  if (t_counting) ++t_allocs;
}

/// Counts the allocations made while it lives (on this thread) into `total`.
class AllocScope {
 public:
  explicit AllocScope(long& total) : total_(total), start_(t_allocs) { t_counting = true; }
  ~AllocScope() {
    t_counting = false;
    total_ += t_allocs - start_;
  }
  AllocScope(const AllocScope&) = delete;
  AllocScope& operator=(const AllocScope&) = delete;

 private:
  long& total_;
  long start_;
};
}  // namespace

extern "C" {
void* malloc(std::size_t n) noexcept {
  noteAlloc();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) noexcept {
  noteAlloc();
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) noexcept {
  noteAlloc();
  return __libc_realloc(p, n);
}
void free(void* p) noexcept { __libc_free(p); }
void* memalign(std::size_t a, std::size_t n) noexcept {
  noteAlloc();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) noexcept {
  noteAlloc();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) noexcept {
  if (a < sizeof(void*) || (a & (a - 1)) != 0) return EINVAL;
  noteAlloc();
  void* p = __libc_memalign(a, n);
  if (!p && n != 0) return ENOMEM;
  *out = p;
  return 0;
}
}

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// ---------------------------------------------------------------------------------------------------------
// Synthetic scene, computed analytically: back wall at 2.5 m, a vertical plane strip at 1.2 m, a sphere at
// 0.9 m; colour cameras 6 cm left and right of the ToF, toed in by 1°; random-noise textures.
// ---------------------------------------------------------------------------------------------------------
struct Scene {
  int width = 0, height = 0;  // ToF
  tricam::Rig rig;
  tricam::AlignedVector<float> x, y, z;  // planar ToF xyz (NaN = no depth), 64-byte aligned like a TofImage
  tricam::XyzView xyz;
  std::vector<cv::Mat> images;            // CV_8UC3 BGR
  std::vector<tricam::ImageView> views;   // the same images for tricam
  std::string label;                      // "176x144"
};

tricam::Pose toeIn(double centre_x, double toe_deg) {
  // Camera axes in the ToF frame: z' = (sin θ, 0, cos θ) with θ > 0 for the left camera (turned towards +x).
  const double th = toe_deg * M_PI / 180.0 * (centre_x < 0 ? 1.0 : -1.0);
  const double c = std::cos(th), s = std::sin(th);
  // camera → ToF: M = Ry(θ); ToF → camera: R = Mᵀ, t = −R C.
  tricam::Pose p;
  p.R = {c, 0, -s, 0, 1, 0, s, 0, c};
  const double C[3] = {centre_x, 0, 0};
  for (int r = 0; r < 3; ++r) p.t[r] = -(p.R[r * 3] * C[0] + p.R[r * 3 + 1] * C[1] + p.R[r * 3 + 2] * C[2]);
  return p;
}

std::unique_ptr<Scene> makeScene(int w, int h, int cw, int ch, double cf) {
  auto s = std::make_unique<Scene>();
  s->width = w;
  s->height = h;
  s->label = std::to_string(w) + "x" + std::to_string(h);
  tricam::Rig& rig = s->rig;
  rig.tof.width = w;
  rig.tof.height = h;
  rig.tof.fx = rig.tof.fy = 250.0 * w / 176.0;
  rig.tof.cx = (w - 1) / 2.0;
  rig.tof.cy = (h - 1) / 2.0;
  for (int k = 0; k < 2; ++k) {
    tricam::ColorCamera cam;
    cam.name = k == 0 ? "left" : "right";
    cam.model.width = cw;
    cam.model.height = ch;
    cam.model.fx = cam.model.fy = cf;
    cam.model.cx = (cw - 1) / 2.0;
    cam.model.cy = (ch - 1) / 2.0;
    cam.model.dist = {-0.2, 0.1, 0.001, -0.001, 0.0};
    cam.pose = toeIn(k == 0 ? -0.06 : 0.06, 1.0);
    rig.cameras.push_back(cam);
  }
  rig.validate("bench");

  const std::size_t n = static_cast<std::size_t>(w) * h;
  s->x.resize(n);
  s->y.resize(n);
  s->z.resize(n);
  cv::RNG rng(0x7121ca3);
  const double sc[3] = {0.15, 0.02, 0.9}, sr = 0.12;  // sphere
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      const double dx = (c - rig.tof.cx) / rig.tof.fx, dy = (r - rig.tof.cy) / rig.tof.fy;  // ray (dx, dy, 1)
      double t = 2.5;                                                                       // back wall
      const double sx = dx * 1.2, sy = dy * 1.2;                                            // strip at 1.2 m
      if (sx >= -0.32 && sx <= -0.12 && sy >= -0.25 && sy <= 0.3) t = 1.2;
      const double a = dx * dx + dy * dy + 1.0, b = -2.0 * (dx * sc[0] + dy * sc[1] + sc[2]),
                   cc = sc[0] * sc[0] + sc[1] * sc[1] + sc[2] * sc[2] - sr * sr;
      const double disc = b * b - 4 * a * cc;
      if (disc >= 0) {
        const double ts = (-b - std::sqrt(disc)) / (2 * a);
        if (ts > 0 && ts < t) t = ts;
      }
      if (rng.uniform(0.0, 1.0) < 0.005) {  // ToF dropouts (low amplitude)
        s->x[i] = s->y[i] = s->z[i] = kNaN;
        continue;
      }
      s->x[i] = static_cast<float>(dx * t);
      s->y[i] = static_cast<float>(dy * t);
      s->z[i] = static_cast<float>(t);
    }
  s->xyz.x = s->x.data();
  s->xyz.y = s->y.data();
  s->xyz.z = s->z.data();
  s->xyz.stride = 1;
  s->xyz.width = w;
  s->xyz.height = h;

  for (int k = 0; k < 2; ++k) {
    cv::Mat img(ch, cw, CV_8UC3);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    s->images.push_back(img);
    tricam::ImageView v;
    v.data = img.data;
    v.width = img.cols;
    v.height = img.rows;
    v.channels = 3;
    v.step = img.step[0];
    s->views.push_back(v);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------------------
// What the baselines need from OpenCV: K, distortion, rvec/tvec, Rt 4×4.
// ---------------------------------------------------------------------------------------------------------
struct CvCamera {
  int width = 0, height = 0;
  cv::Matx33d K;
  cv::Mat dist;  // 1×5 double
  cv::Vec3d rvec, tvec;
  cv::Matx44d Rt;
  float R[9], t[3];  // to compute the depth in the camera frame, which projectPoints does not return
};

CvCamera toCv(const tricam::ColorCamera& cc) {
  CvCamera c;
  c.width = cc.model.width;
  c.height = cc.model.height;
  c.K = cv::Matx33d(cc.model.fx, 0, cc.model.cx, 0, cc.model.fy, cc.model.cy, 0, 0, 1);
  c.dist = cv::Mat(1, 5, CV_64F);
  for (int k = 0; k < 5; ++k) c.dist.at<double>(k) = cc.model.dist[k];
  cv::Matx33d R;
  for (int k = 0; k < 9; ++k) R.val[k] = cc.pose.R[k];
  cv::Rodrigues(R, c.rvec);
  c.tvec = cv::Vec3d(cc.pose.t[0], cc.pose.t[1], cc.pose.t[2]);
  c.Rt = cv::Matx44d::eye();
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) c.Rt(r, k) = R(r, k);
    c.Rt(r, 3) = cc.pose.t[r];
  }
  for (int k = 0; k < 9; ++k) c.R[k] = static_cast<float>(cc.pose.R[k]);
  for (int k = 0; k < 3; ++k) c.t[k] = static_cast<float>(cc.pose.t[k]);
  return c;
}

inline bool inImage(const cv::Point2f& p, int w, int h) {
  return p.x >= 0.0f && p.x <= static_cast<float>(w - 1) && p.y >= 0.0f && p.y <= static_cast<float>(h - 1);
}

/// Bilinear BGR sample at (u, v) inside [0, w−1] × [0, h−1], packed as PCL's rgba with alpha 255.
inline std::uint32_t bilinearBgr(const cv::Mat& img, float u, float v) {
  const int x0 = std::min(static_cast<int>(u), img.cols - 2), y0 = std::min(static_cast<int>(v), img.rows - 2);
  const float fx = u - x0, fy = v - y0;
  const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
  const std::uint8_t* a = img.ptr<std::uint8_t>(y0) + 3 * x0;
  const std::uint8_t* d = img.ptr<std::uint8_t>(y0 + 1) + 3 * x0;
  std::uint32_t ch[3];
  for (int k = 0; k < 3; ++k)
    ch[k] = static_cast<std::uint8_t>(w00 * a[k] + w01 * a[3 + k] + w10 * d[k] + w11 * d[3 + k] + 0.5f);
  return 0xff000000u | (ch[2] << 16) | (ch[1] << 8) | ch[0];
}

/// The user's organized output: xyz (NaN where there is no depth) and the colour of the chosen camera.
void writeCloud(const Scene& s, const std::vector<std::uint8_t> vis[2], const std::vector<cv::Point2f> px[2],
                pcl::PointCloud<pcl::PointXYZRGBA>& cloud) {
  const std::size_t n = s.x.size();
  for (std::size_t i = 0; i < n; ++i) {
    pcl::PointXYZRGBA& p = cloud.points[i];
    const float z = s.z[i];
    if (z > 0.0f && std::isfinite(z)) {
      p.x = s.x[i];
      p.y = s.y[i];
      p.z = z;
    } else {
      p.x = p.y = p.z = kNaN;
    }
    const int c = vis[0][i] ? 0 : vis[1][i] ? 1 : -1;  // left first, right if occluded (or outside) there
    p.rgba = c < 0 ? 0u : bilinearBgr(s.images[c], px[c][i].x, px[c][i].y);
  }
  cloud.width = static_cast<std::uint32_t>(s.width);
  cloud.height = static_cast<std::uint32_t>(s.height);
  cloud.is_dense = false;
}

void setCommonCounters(benchmark::State& st, const Scene& s, long allocs, long coloured, long occl_l, long occl_r) {
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(s.x.size()));
  st.counters["allocs_per_frame"] = benchmark::Counter(static_cast<double>(allocs), benchmark::Counter::kAvgIterations);
  st.counters["coloured"] = static_cast<double>(coloured);
  st.counters["occl_L"] = static_cast<double>(occl_l);
  st.counters["occl_R"] = static_cast<double>(occl_r);
}

long countColoured(const pcl::PointCloud<pcl::PointXYZRGBA>& cloud) {
  long k = 0;
  for (const auto& p : cloud.points) k += p.a == 255;
  return k;
}

// ---------------------------------------------------------------------------------------------------------
// BM_Fuse: tricam::Fuser::fuse (projection, the default occlusion detector for both cameras, kPrimary compensation)
// and tricam::toPointCloud into a pre-sized organized cloud.
// ---------------------------------------------------------------------------------------------------------
void BM_Fuse(benchmark::State& st, const Scene* s) {
  tricam::Fuser fuser(s->rig);  // default options: the default detector (kVisibility), compensation on
  fuser.checkInputs(s->xyz, s->views);
  tricam::FusedFrame out;
  fuser.allocate(out);
  pcl::PointCloud<pcl::PointXYZRGBA> cloud(static_cast<std::uint32_t>(s->width), static_cast<std::uint32_t>(s->height));
  long allocs = 0;
  for (auto _ : st) {
    AllocScope count(allocs);
    fuser.fuse(s->xyz, s->views, out);
    tricam::toPointCloud(s->xyz, out, cloud);
    benchmark::DoNotOptimize(cloud.points.data());
    benchmark::ClobberMemory();
  }
  long occl[2] = {0, 0};
  for (std::size_t i = 0; i < out.occluded.size(); ++i)
    for (int c = 0; c < 2; ++c) occl[c] += (out.occluded[i] >> c) & 1;
  setCommonCounters(st, *s, allocs, countColoured(cloud), occl[0], occl[1]);
}


// ---------------------------------------------------------------------------------------------------------
// Stages of BM_Fuse, to see where its time goes (not part of the comparison): the projection into both
// cameras, the default detector on both cameras' precomputed projections, and toPointCloud.
// ---------------------------------------------------------------------------------------------------------
void BM_StageProject(benchmark::State& st, const Scene* s) {
  std::vector<tricam::CameraVisibility> cams;
  for (const auto& cc : s->rig.cameras) cams.emplace_back(cc.model, cc.pose, s->rig.tof.fx);
  const tricam::OcclusionParams p;
  for (auto& c : cams) c.reserve(s->x.size(), p);
  for (auto _ : st) {
    for (auto& c : cams) c.compute(s->xyz, p, false);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(2 * s->x.size()));
}

void BM_StageDetect(benchmark::State& st, const Scene* s) {
  std::vector<tricam::CameraVisibility> cams;
  for (const auto& cc : s->rig.cameras) cams.emplace_back(cc.model, cc.pose, s->rig.tof.fx);
  const tricam::OcclusionParams p;
  tricam::AlignedVector<std::uint8_t> status[2];
  for (int c = 0; c < 2; ++c) {
    cams[c].reserve(s->x.size(), p);
    cams[c].compute(s->xyz, p, false);
    status[c] = cams[c].status();
  }
  // The key footprint CameraVisibility uses (one ToF pixel in colour pixels along the rows).
  const float fp = 2.0f * static_cast<float>(0.5 * (s->rig.cameras[0].model.fx / s->rig.tof.fx));
  for (auto _ : st) {
    for (int c = 0; c < 2; ++c) {
      std::copy(cams[c].status().begin(), cams[c].status().end(), status[c].begin());
      tricam::detectOcclusionScan(cams[c].u().data(), cams[c].v().data(), cams[c].depth().data(), status[c].data(),
                                  s->width, s->height, cams[c].plan(), p, fp);
    }
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(2 * s->x.size()));
}

/// The mixed-pixel detector over the frame, with an amplitude image (as the SR4000 delivers it).
void BM_StageMixed(benchmark::State& st, const Scene* s) {
  const std::vector<std::uint16_t> amplitude(s->x.size(), static_cast<std::uint16_t>(1000 << 2));
  std::vector<std::uint8_t> mixed(s->x.size());
  tricam::MixedPixelDetector detector(s->width, s->height);
  for (auto _ : st) {
    detector.detect(s->z.data(), amplitude.data(), mixed.data());
    benchmark::DoNotOptimize(mixed.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(s->x.size()));
}

/// One detector on both cameras' precomputed projections (the same frame for every method): the status reset
/// plus the detection itself, as CameraVisibility::compute runs it after the projection.
void BM_Detect(benchmark::State& st, const Scene* s, tricam::OcclusionMethod method) {
  tricam::OcclusionParams p;
  p.method = method;
  std::vector<tricam::CameraVisibility> cams;
  for (const auto& cc : s->rig.cameras) cams.emplace_back(cc.model, cc.pose, s->rig.tof.fx);
  for (auto& c : cams) {
    c.reserve(s->x.size(), p);
    c.compute(s->xyz, p, false);
  }
  tricam::AlignedVector<std::uint8_t> projected[2], status[2];
  for (int c = 0; c < 2; ++c) projected[c] = status[c] = cams[c].status();
  long allocs = 0;
  long occl[2] = {0, 0};
  for (auto _ : st) {
    AllocScope count(allocs);
    for (int c = 0; c < 2; ++c) {
      std::copy(projected[c].begin(), projected[c].end(), status[c].begin());
      cams[c].detect(s->xyz, p, status[c].data());
    }
    benchmark::ClobberMemory();
  }
  for (int c = 0; c < 2; ++c)
    for (std::uint8_t v : status[c]) occl[c] += v == tricam::kOccluded;
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(2 * s->x.size()));
  st.counters["allocs_per_frame"] = benchmark::Counter(static_cast<double>(allocs), benchmark::Counter::kAvgIterations);
  st.counters["occl_L"] = static_cast<double>(occl[0]);
  st.counters["occl_R"] = static_cast<double>(occl[1]);
}

void BM_StageCloud(benchmark::State& st, const Scene* s) {
  tricam::Fuser fuser(s->rig);
  tricam::FusedFrame out;
  fuser.allocate(out);
  fuser.fuse(s->xyz, s->views, out);
  pcl::PointCloud<pcl::PointXYZRGBA> cloud(static_cast<std::uint32_t>(s->width), static_cast<std::uint32_t>(s->height));
  for (auto _ : st) {
    tricam::toPointCloud(s->xyz, out, cloud);
    benchmark::DoNotOptimize(cloud.points.data());
    benchmark::ClobberMemory();
  }
}


// Counters of a baseline run: the points each camera judged occluded (in front, inside its image, not visible).
void reportBaseline(benchmark::State& st, const Scene& s, const CvCamera (&cams)[2], const std::vector<std::uint8_t> (&vis)[2],
                    const std::vector<float> (&zc)[2], const std::vector<cv::Point2f> (&px)[2], long allocs,
                    const pcl::PointCloud<pcl::PointXYZRGBA>& cloud) {
  long occl[2] = {0, 0};
  for (int c = 0; c < 2; ++c)
    for (std::size_t i = 0; i < s.x.size(); ++i)
      occl[c] += !vis[c][i] && zc[c][i] > 0.0f && std::isfinite(s.z[i]) && inImage(px[c][i], cams[c].width, cams[c].height);
  setCommonCounters(st, s, allocs, countColoured(cloud), occl[0], occl[1]);
}

// ---------------------------------------------------------------------------------------------------------
// BM_BaselineProjectPoints: cv::projectPoints per camera, a min-depth z-buffer at colour resolution (one
// pixel per point), a depth test with 1 % tolerance, bilinear colour from the left camera or, if the point
// is hidden there, from the right one.
// ---------------------------------------------------------------------------------------------------------
void BM_BaselineProjectPoints(benchmark::State& st, const Scene* s) {
  const std::size_t n = s->x.size();
  const CvCamera cams[2] = {toCv(s->rig.cameras[0]), toCv(s->rig.cameras[1])};
  std::vector<cv::Point3f> obj(n);
  std::vector<cv::Point2f> px[2];
  std::vector<float> zc[2];
  std::vector<std::uint8_t> vis[2];
  cv::Mat1f zbuf[2];
  for (int c = 0; c < 2; ++c) {
    px[c].resize(n);
    zc[c].resize(n);
    vis[c].resize(n);
    zbuf[c].create(cams[c].height, cams[c].width);
  }
  pcl::PointCloud<pcl::PointXYZRGBA> cloud(static_cast<std::uint32_t>(s->width), static_cast<std::uint32_t>(s->height));
  const float inf = std::numeric_limits<float>::infinity();
  long allocs = 0;
  for (auto _ : st) {
    AllocScope count(allocs);
    for (std::size_t i = 0; i < n; ++i) obj[i] = cv::Point3f(s->x[i], s->y[i], s->z[i]);
    for (int c = 0; c < 2; ++c) {
      const CvCamera& cam = cams[c];
      cv::projectPoints(obj, cam.rvec, cam.tvec, cam.K, cam.dist, px[c]);
      for (std::size_t i = 0; i < n; ++i)
        zc[c][i] = cam.R[6] * obj[i].x + cam.R[7] * obj[i].y + cam.R[8] * obj[i].z + cam.t[2];
      zbuf[c].setTo(inf);
      for (std::size_t i = 0; i < n; ++i) {  // splat: min depth per colour pixel
        const cv::Point2f p = px[c][i];
        if (!(zc[c][i] > 0.0f) || !std::isfinite(p.x) || !std::isfinite(p.y)) continue;
        const int x = cvRound(p.x), y = cvRound(p.y);
        if (x < 0 || y < 0 || x >= cam.width || y >= cam.height) continue;
        float& b = zbuf[c](y, x);
        b = std::min(b, zc[c][i]);
      }
      for (std::size_t i = 0; i < n; ++i) {  // depth test
        const cv::Point2f p = px[c][i];
        bool v = zc[c][i] > 0.0f && inImage(p, cam.width, cam.height);
        if (v) v = zc[c][i] <= zbuf[c](cvRound(p.y), cvRound(p.x)) * 1.01f;
        vis[c][i] = v;
      }
    }
    writeCloud(*s, vis, px, cloud);
    benchmark::DoNotOptimize(cloud.points.data());
    benchmark::ClobberMemory();
  }
  reportBaseline(st, *s, cams, vis, zc, px, allocs, cloud);
}

// ---------------------------------------------------------------------------------------------------------
// BM_BaselineRegisterDepth: cv::rgbd::registerDepth per camera (the ToF as an undistorted pinhole depth
// camera, float depth in metres); a point is visible in a camera if the registered depth at its projected
// pixel (cv::projectPoints) is within 1 % of its own depth there. Colour as above.
// ---------------------------------------------------------------------------------------------------------
void BM_BaselineRegisterDepth(benchmark::State& st, const Scene* s) {
  const std::size_t n = s->x.size();
  const CvCamera cams[2] = {toCv(s->rig.cameras[0]), toCv(s->rig.cameras[1])};
  const tricam::CameraModel& tm = s->rig.tof;
  const cv::Matx33d Ktof(tm.fx, 0, tm.cx, 0, tm.fy, tm.cy, 0, 0, 1);
  cv::Mat1f depth(s->height, s->width);
  std::vector<cv::Point3f> obj(n);
  std::vector<cv::Point2f> px[2];
  std::vector<float> zc[2];
  std::vector<std::uint8_t> vis[2];
  cv::Mat reg[2];
  for (int c = 0; c < 2; ++c) {
    px[c].resize(n);
    zc[c].resize(n);
    vis[c].resize(n);
  }
  pcl::PointCloud<pcl::PointXYZRGBA> cloud(static_cast<std::uint32_t>(s->width), static_cast<std::uint32_t>(s->height));
  long allocs = 0;
  for (auto _ : st) {
    AllocScope count(allocs);
    for (std::size_t i = 0; i < n; ++i) obj[i] = cv::Point3f(s->x[i], s->y[i], s->z[i]);
    for (int r = 0; r < s->height; ++r)  // depth = the ToF z (NaN = no depth)
      std::copy_n(s->z.data() + static_cast<std::size_t>(r) * s->width, s->width, depth.ptr<float>(r));
    for (int c = 0; c < 2; ++c) {
      const CvCamera& cam = cams[c];
      cv::rgbd::registerDepth(Ktof, cam.K, cam.dist, cam.Rt, depth, cv::Size(cam.width, cam.height), reg[c], false);
      cv::projectPoints(obj, cam.rvec, cam.tvec, cam.K, cam.dist, px[c]);
      const cv::Mat1f r(reg[c]);  // header only
      for (std::size_t i = 0; i < n; ++i) {
        const cv::Point2f p = px[c][i];
        const float z = cam.R[6] * obj[i].x + cam.R[7] * obj[i].y + cam.R[8] * obj[i].z + cam.t[2];
        zc[c][i] = z;
        bool v = z > 0.0f && inImage(p, cam.width, cam.height);
        if (v) v = std::abs(r(cvRound(p.y), cvRound(p.x)) - z) <= 0.01f * z;  // NaN (hole) ⇒ not visible
        vis[c][i] = v;
      }
    }
    writeCloud(*s, vis, px, cloud);
    benchmark::DoNotOptimize(cloud.points.data());
    benchmark::ClobberMemory();
  }
  reportBaseline(st, *s, cams, vis, zc, px, allocs, cloud);
}

#if defined(__x86_64__) && defined(__GNUC__)
void BM_CoreClock(benchmark::State& st) {
  constexpr int kAdds = 4096;  // per iteration, each depending on the one before
  std::uint64_t x = 0;
  for (auto _ : st) {
    for (int i = 0; i < kAdds / 16; ++i) {
      asm volatile(
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
          : "+r"(x));
    }
  }
  benchmark::DoNotOptimize(x);
  st.counters["adds_per_second"] =
      benchmark::Counter(static_cast<double>(st.iterations()) * kAdds, benchmark::Counter::kIsRate);
}
#endif

void BM_L3Read(benchmark::State& st) {
  // 6 MB: beyond the L2 of the machines here (1 MB per core), within their L3. One 8-byte load per 64-byte
  // line, so the time is the lines' transfer, not the loads.
  static std::vector<std::uint64_t> buf(std::size_t{6} << 17, 1);
  std::uint64_t sum = 0;
  for (auto _ : st) {
    for (std::size_t i = 0; i < buf.size(); i += 8) sum += buf[i];
    benchmark::DoNotOptimize(sum);
  }
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(buf.size() * 8));
}

}  // namespace

int main(int argc, char** argv) {
  {  // The allocation counter must see operator new, or allocs_per_frame = 0 would mean nothing.
    long seen = 0;
    {
      AllocScope count(seen);
      std::vector<char> probe(64);
      benchmark::DoNotOptimize(probe.data());
    }
    if (seen == 0) {
      std::fprintf(stderr, "tricam-bench: the allocation counter does not see operator new\n");
      return 1;
    }
  }
  cv::setNumThreads(0);  // every benchmark on one thread
  static std::vector<std::unique_ptr<Scene>> scenes;
  scenes.push_back(makeScene(176, 144, 1024, 768, 1100.0));
  scenes.push_back(makeScene(640, 480, 1920, 1080, 1650.0));
  for (const auto& sp : scenes) {
    const Scene* s = sp.get();
    benchmark::RegisterBenchmark(("BM_Fuse/" + s->label).c_str(), BM_Fuse, s)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_BaselineProjectPoints/" + s->label).c_str(), BM_BaselineProjectPoints, s)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_BaselineRegisterDepth/" + s->label).c_str(), BM_BaselineRegisterDepth, s)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_StageProject/" + s->label).c_str(), BM_StageProject, s)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_StageDetect/" + s->label).c_str(), BM_StageDetect, s)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_StageCloud/" + s->label).c_str(), BM_StageCloud, s)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_StageMixed/" + s->label).c_str(), BM_StageMixed, s)
        ->Unit(benchmark::kMicrosecond);
    for (const auto m : {tricam::OcclusionMethod::kPaper, tricam::OcclusionMethod::kImproved,
                         tricam::OcclusionMethod::kZBuffer, tricam::OcclusionMethod::kMesh,
                         tricam::OcclusionMethod::kVisibility})
      benchmark::RegisterBenchmark(("BM_Detect/" + std::string(tricam::toString(m)) + "/" + s->label).c_str(),
                                   BM_Detect, s, m)
          ->Unit(benchmark::kMicrosecond);
  }
#if defined(__x86_64__) && defined(__GNUC__)
  benchmark::RegisterBenchmark("BM_CoreClock", BM_CoreClock)->Unit(benchmark::kMicrosecond);
#endif
  benchmark::RegisterBenchmark("BM_L3Read", BM_L3Read)->Unit(benchmark::kMicrosecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
