// Recordings damaged in every way a crash or a bad disk can: cut at every file boundary and at byte offsets in
// every file type, bytes flipped in the images and planes, rig.yaml missing, index lines repeated or out of
// order, and tricam-grab killed with SIGKILL while recording. Each case plays exactly the frame sets before the
// damage, bit for bit, and reports the damage in one line that names the file.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include <tricam/devices/recording.h>
#include <tricam/sim/virtual_rig.h>

namespace {

using namespace tricam;
namespace fs = std::filesystem;

const std::string kData = TRICAM_DATA_DIR;
const std::string kTmp = TRICAM_TEST_TMP;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

/// The reference rig with small sensors, so that a recording is a few hundred kilobytes.
Rig smallRig() {
  Rig rig = Rig::load(kData + "/rigs/tricam.yaml");
  auto shrink = [](CameraModel& m, int f) {
    m.width /= f;
    m.height /= f;
    m.fx /= f;
    m.fy /= f;
    m.cx /= f;
    m.cy /= f;
  };
  shrink(rig.tof, 4);
  for (auto& c : rig.cameras) shrink(c.model, 16);
  return rig;
}

RawFrameSet makeSet(const Rig& rig, std::uint64_t index, bool with_right, std::mt19937& rng) {
  RawFrameSet s;
  s.index = index;
  s.tof_timestamp = 0.1 * static_cast<double>(index) + 1e-7;
  auto tof = std::make_shared<TofImage>();
  tof->resize(rig.tof.width, rig.tof.height);
  tof->range_m = 5;
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (std::size_t i = 0; i < tof->size(); ++i) {
    tof->distance[i] = static_cast<std::uint16_t>(rng() & 0xFFFC);
    tof->amplitude[i] = static_cast<std::uint16_t>(rng() & 0x7FFC);
    tof->confidence[i] = static_cast<std::uint16_t>(rng());
    tof->x[i] = u(rng);
    tof->y[i] = i % 7 == 0 ? NAN : u(rng);
    tof->z[i] = 1.f + u(rng);
  }
  s.tof = tof;
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    if (c == 0 || with_right) {
      cv::Mat img(rig.cameras[c].model.height, rig.cameras[c].model.width, CV_8UC3);
      for (auto it = img.begin<cv::Vec3b>(); it != img.end<cv::Vec3b>(); ++it)
        *it = cv::Vec3b(static_cast<uchar>(rng()), static_cast<uchar>(rng()), static_cast<uchar>(rng()));
      s.images.push_back(std::make_shared<const cv::Mat>(img));
      s.image_timestamps.push_back(s.tof_timestamp + 0.001 * static_cast<double>(c + 1));
    } else {
      s.images.push_back(nullptr);
      s.image_timestamps.push_back(NAN);
    }
  }
  return s;
}

bool sameSet(const RawFrameSet& a, const RawFrameSet& b) {
  const std::size_t n = a.tof->size();
  if (a.index != b.index || std::memcmp(&a.tof_timestamp, &b.tof_timestamp, sizeof(double)) != 0 || b.tof->size() != n)
    return false;
  if (std::memcmp(a.tof->x.data(), b.tof->x.data(), n * 4) != 0 || std::memcmp(a.tof->y.data(), b.tof->y.data(), n * 4) != 0 ||
      std::memcmp(a.tof->z.data(), b.tof->z.data(), n * 4) != 0)
    return false;
  if (a.tof->distance != b.tof->distance || a.tof->amplitude != b.tof->amplitude || a.tof->confidence != b.tof->confidence)
    return false;
  if (a.images.size() != b.images.size()) return false;
  for (std::size_t c = 0; c < a.images.size(); ++c) {
    if (!a.images[c] != !b.images[c]) return false;
    if (!a.images[c]) continue;
    if (a.images[c]->size() != b.images[c]->size() || cv::norm(*a.images[c], *b.images[c], cv::NORM_INF) != 0) return false;
    if (std::memcmp(&a.image_timestamps[c], &b.image_timestamps[c], sizeof(double)) != 0) return false;
  }
  return true;
}

/// A message shown to users: one line, and nothing of the code (source paths, C++ signatures, OpenCV's
/// "error: (-2)" decoration).
void expectUserMessage(const std::string& m) {
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  for (const char* bad : {".cpp", ".hpp", ".h:", "::", "OpenCV(", "error: (", "in function", "std::"})
    EXPECT_EQ(m.find(bad), std::string::npos) << "'" << bad << "' in: " << m;
}

/// What a damaged recording yields: through RecordingReader (every set until the first that fails to read)
/// and through the playback device.
struct Outcome {
  std::string open_error;  ///< RecordingReader's constructor threw
  std::vector<RawFrameSet::ConstPtr> sets;
  std::string read_error, damage;
  std::string device_open_error;
  std::vector<double> device_stamps;  ///< ToF timestamps the playback device delivered
  std::vector<std::string> device_errors;
  /// The first damage met in playback order.
  std::string message() const { return !open_error.empty() ? open_error : !read_error.empty() ? read_error : damage; }
};

Outcome play(const std::string& dir) {
  Outcome o;
  try {
    RecordingReader r(dir);
    o.damage = r.damage();
    for (std::size_t k = 0; k < r.frames(); ++k) {
      try {
        o.sets.push_back(r.read(k));
      } catch (const RecordingError& e) {
        o.read_error = e.what();
        break;
      }
    }
  } catch (const RecordingError& e) {
    o.open_error = e.what();
  }
  std::unique_ptr<Device> dev;
  try {
    dev = makePlaybackDevice(dir);
  } catch (const DeviceError& e) {
    o.device_open_error = e.what();
    return o;
  }
  std::mutex m;
  std::condition_variable cv;
  bool ended = false;
  DeviceCallbacks cb;
  cb.frame = [&](StreamFrame&& f) {
    std::lock_guard<std::mutex> l(m);
    if (f.stream == 0) o.device_stamps.push_back(f.timestamp);
  };
  cb.error = [&](int, const std::string& e) {
    std::lock_guard<std::mutex> l(m);
    o.device_errors.push_back(e);
  };
  cb.end = [&] {
    std::lock_guard<std::mutex> l(m);
    ended = true;
    cv.notify_all();
  };
  dev->start(cb);
  {
    std::unique_lock<std::mutex> l(m);
    cv.wait_for(l, std::chrono::seconds(10), [&] { return ended; });
  }
  dev->stop();
  EXPECT_TRUE(ended) << dir << ": the playback device did not end";
  return o;
}

class RecordingDamage : public ::testing::Test {
 protected:
  static constexpr int kSets = 3;
  static std::string pristine_;
  static std::vector<RawFrameSet> originals_;
  /// Everything the writer puts on disk, in write order: rig.yaml, the index header ("index.csv"), then per
  /// set its files and its index line ("index.csv#k").
  static std::vector<std::string> events_;
  static std::vector<std::string> index_lines_;  ///< index.csv's lines, with their '\n'
  std::string dir_;

  static void SetUpTestSuite() {
    // Per process: CTest runs the tests of this suite in parallel processes, each of which sets the suite up.
    pristine_ = kTmp + "/damage_pristine_" + std::to_string(::getpid());
    fs::remove_all(pristine_);
    const Rig rig = smallRig();
    std::mt19937 rng(20240521);
    RecordingWriter w(pristine_, rig);
    events_ = {"rig.yaml", "index.csv"};
    for (int k = 0; k < kSets; ++k) {
      originals_.push_back(makeSet(rig, k, k != 2, rng));  // the last set lacks the right image
      w.write(originals_.back());
      char p[16];
      std::snprintf(p, sizeof p, "%06d_", k);
      for (const char* f : {"distance.png", "amplitude.png", "confidence.png", "xyz.bin", "left.png", "right.png"})
        if (k != 2 || std::strcmp(f, "right.png") != 0) events_.push_back(p + std::string(f));
      events_.push_back("index.csv#" + std::to_string(k));
    }
    std::stringstream ss(slurp(pristine_ + "/index.csv"));
    for (std::string l; std::getline(ss, l);) index_lines_.push_back(l + "\n");
  }
  static void TearDownTestSuite() { fs::remove_all(pristine_); }

  void SetUp() override {
    dir_ = kTmp + "/damage_" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
    restore();
  }
  void TearDown() override { fs::remove_all(dir_); }
  void restore() {
    fs::remove_all(dir_);
    fs::copy(pristine_, dir_);
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  /// Plays dir_ and checks: exactly the original sets `expected` (by position in the recording) are played by
  /// the reader and by the playback device, bit for bit, and the damage is reported in one line containing
  /// every string of `report` (no report expected when `report` is empty).
  void expectPlays(const std::vector<int>& expected, const std::vector<std::string>& report, const std::string& what) {
    SCOPED_TRACE(what);
    const Outcome o = play(dir_);
    ASSERT_EQ(o.sets.size(), expected.size()) << o.message();
    for (std::size_t k = 0; k < expected.size(); ++k)
      EXPECT_TRUE(sameSet(originals_[expected[k]], *o.sets[k])) << "frame set " << k << " differs from the original";
    const std::string msg = o.message();
    if (report.empty()) {
      EXPECT_EQ(msg, "");
    } else {
      for (const std::string& s : report) EXPECT_NE(msg.find(s), std::string::npos) << "'" << s << "' not in: " << msg;
      expectUserMessage(msg);
    }
    // The device plays the same sets and reports the same damage; it refuses a recording it cannot open or
    // that has no complete set.
    if (!o.device_open_error.empty()) {
      EXPECT_TRUE(expected.empty()) << o.device_open_error;
      if (!report.empty()) {
        EXPECT_NE(o.device_open_error.find(report.front()), std::string::npos) << o.device_open_error;
      }
      expectUserMessage(o.device_open_error);
      return;
    }
    EXPECT_EQ(o.open_error, "") << "the device opened what the reader refused";
    ASSERT_EQ(o.device_stamps.size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k)
      EXPECT_EQ(o.device_stamps[k], originals_[expected[k]].tof_timestamp) << "device frame " << k;
    if (report.empty()) {
      EXPECT_TRUE(o.device_errors.empty()) << o.device_errors.front();
    } else {
      ASSERT_EQ(o.device_errors.size(), 1u);
      EXPECT_NE(o.device_errors[0].find(report.front()), std::string::npos) << o.device_errors[0];
      expectUserMessage(o.device_errors[0]);
    }
  }
};
std::string RecordingDamage::pristine_;
std::vector<RawFrameSet> RecordingDamage::originals_;
std::vector<std::string> RecordingDamage::events_;
std::vector<std::string> RecordingDamage::index_lines_;

TEST_F(RecordingDamage, TheUndamagedRecordingPlaysCompletely) { expectPlays({0, 1, 2}, {}, "undamaged"); }

// A crash after any write: the files written so far are on disk, the index holds the lines appended so far.
TEST_F(RecordingDamage, CutAtEveryFileBoundaryPlaysTheSetsTheIndexCompleted) {
  for (std::size_t cut = 0; cut <= events_.size(); ++cut) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::string index;
    int lines = 0;
    std::string first_unlisted;  // the first file (by name) of a set the index does not list yet
    std::vector<std::string> unlisted;
    for (std::size_t e = 0; e < cut; ++e) {
      const std::string& ev = events_[e];
      if (ev == "index.csv") {
        index = index_lines_[0] + index_lines_[1];
      } else if (ev.rfind("index.csv#", 0) == 0) {
        index += index_lines_[2 + lines++];
        unlisted.clear();
      } else {
        fs::copy_file(pristine_ + "/" + ev, path(ev));
        if (ev != "rig.yaml") unlisted.push_back(ev);
      }
    }
    if (cut >= 2) spit(path("index.csv"), index);
    std::vector<int> expected;
    for (int k = 0; k < lines; ++k) expected.push_back(k);
    const std::string what = "cut after " + (cut ? events_[cut - 1] : std::string("nothing"));
    if (cut < 2) {
      expectPlays({}, {"index.csv", "not a recording"}, what);
    } else if (unlisted.empty()) {
      expectPlays(expected, {}, what);  // indistinguishable from a recording that ended there
    } else {
      std::sort(unlisted.begin(), unlisted.end());
      expectPlays(expected, {unlisted.front(), "no line in index.csv", "cut off"}, what);
    }
  }
}

// Files lost from the end (in write order) while the index still lists their sets.
TEST_F(RecordingDamage, FilesDeletedFromTheEndStopPlaybackAtTheFirstMissingOne) {
  for (std::size_t from = 2; from < events_.size(); ++from) {
    if (events_[from].rfind("index.csv", 0) == 0) continue;
    restore();
    for (std::size_t e = from; e < events_.size(); ++e)
      if (events_[e].rfind("index.csv", 0) != 0) fs::remove(path(events_[e]));
    const int set = std::stoi(events_[from].substr(0, 6));
    std::vector<int> expected;
    for (int k = 0; k < set; ++k) expected.push_back(k);
    expectPlays(expected, {events_[from], "missing"}, "deleted from " + events_[from]);
  }
}

TEST_F(RecordingDamage, IndexCutAtEveryBytePlaysTheCompleteLines) {
  const std::string index = slurp(pristine_ + "/index.csv");
  const std::size_t header = index_lines_[0].size() + index_lines_[1].size();
  for (std::size_t cut = 0; cut < index.size(); ++cut) {
    restore();
    spit(path("index.csv"), index.substr(0, cut));
    const std::string what = "index.csv cut at byte " + std::to_string(cut);
    if (cut < header) {
      expectPlays({}, {"index.csv", cut < index_lines_[0].size() ? "line 1" : "line 2"}, what);
      continue;
    }
    // Complete lines play; a partial line is reported as truncated, a cut at a line end by the files of the
    // sets after it.
    std::size_t complete = 0, end = header;
    while (complete < kSets && end + index_lines_[2 + complete].size() <= cut) end += index_lines_[2 + complete++].size();
    std::vector<int> expected;
    for (std::size_t k = 0; k < complete; ++k) expected.push_back(static_cast<int>(k));
    if (cut == end) {
      char first[16];
      std::snprintf(first, sizeof first, "%06zu_", complete);
      expectPlays(expected, {first, "no line in index.csv"}, what);
    } else {
      expectPlays(expected, {"index.csv", "line " + std::to_string(3 + complete), "truncated"}, what);
    }
  }
}

// Every file type of the middle set cut at offsets spread through it: sets before it play, it is reported.
TEST_F(RecordingDamage, FilesCutAtByteOffsetsAreReported) {
  for (const char* f : {"000001_distance.png", "000001_amplitude.png", "000001_confidence.png", "000001_xyz.bin",
                        "000001_left.png", "000001_right.png"}) {
    const std::string original = slurp(pristine_ + "/" + f);
    const std::size_t n = original.size();
    const bool png = std::string(f).find(".png") != std::string::npos;
    for (std::size_t cut : {std::size_t{0}, std::size_t{1}, std::size_t{8}, std::size_t{20}, std::size_t{33}, n / 5,
                            n / 3, n / 2, 2 * n / 3, n - 12, n - 8, n - 4, n - 1}) {
      restore();
      spit(path(f), original.substr(0, cut));
      expectPlays({0}, {f, png ? "unreadable" : "shorter than"}, std::string(f) + " cut at byte " + std::to_string(cut));
    }
  }
}

TEST_F(RecordingDamage, RigCutAtByteOffsetsIsReported) {
  const std::string rig = slurp(pristine_ + "/rig.yaml");
  std::vector<std::size_t> cuts;
  for (std::size_t k = 0; k < 40; ++k) cuts.push_back(k * (rig.size() - 1) / 40);
  for (std::size_t p = rig.find('\n'); p + 1 < rig.size() - 1; p = rig.find('\n', p + 1)) cuts.push_back(p + 1);
  cuts.push_back(rig.size() - 2);  // only "]\n" missing
  for (std::size_t cut : cuts) {
    restore();
    spit(path("rig.yaml"), rig.substr(0, cut));
    expectPlays({}, {"rig.yaml"}, "rig.yaml cut at byte " + std::to_string(cut));
  }
}

TEST_F(RecordingDamage, FlippedBytesInImagesAndPlanesAreReported) {
  std::mt19937 rng(777);
  for (const char* f : {"000001_distance.png", "000001_amplitude.png", "000001_confidence.png", "000001_xyz.bin",
                        "000001_left.png", "000001_right.png"}) {
    const std::string original = slurp(pristine_ + "/" + f);
    const bool png = std::string(f).find(".png") != std::string::npos;
    std::vector<std::size_t> offsets{0, original.size() - 1};  // the signature (or first float), the last byte
    for (int k = 0; k < 6; ++k) offsets.push_back(rng() % original.size());
    for (std::size_t at : offsets) {
      restore();
      std::string bytes = original;
      bytes[at] = static_cast<char>(bytes[at] ^ static_cast<char>(1 + rng() % 255));
      spit(path(f), bytes);
      expectPlays({0}, {f, png ? "unreadable" : "CRC-32"}, std::string(f) + " flipped at byte " + std::to_string(at));
    }
  }
}

TEST_F(RecordingDamage, MissingRigIsReported) {
  fs::remove(path("rig.yaml"));
  expectPlays({}, {"rig.yaml", "cannot open"}, "no rig.yaml");
}

TEST_F(RecordingDamage, IndexListingASetTwiceStopsBeforeTheRepeat) {
  spit(path("index.csv"), index_lines_[0] + index_lines_[1] + index_lines_[2] + index_lines_[3] + index_lines_[3] +
                              index_lines_[4]);
  expectPlays({0, 1}, {"index.csv", "line 5", "frame set 1 is listed twice"}, "set 1 twice");
}

TEST_F(RecordingDamage, IndexOutOfOrderStopsBeforeTheSetThatGoesBack) {
  spit(path("index.csv"), index_lines_[0] + index_lines_[1] + index_lines_[2] + index_lines_[4] + index_lines_[3]);
  expectPlays({0, 2}, {"index.csv", "line 5", "frame set 1 comes after frame set 2"}, "sets 2 and 1 swapped");
}

// A version 1 recording (xyz planes without a CRC) still plays bit for bit; its planes' size is checked.
TEST_F(RecordingDamage, Version1RecordingsWithoutTheCrcStillPlay) {
  std::string index = slurp(path("index.csv"));
  index.replace(index.find("recording 2"), 11, "recording 1");
  spit(path("index.csv"), index);
  for (int k = 0; k < kSets; ++k) {
    char f[32];
    std::snprintf(f, sizeof f, "%06d_xyz.bin", k);
    const std::string bytes = slurp(path(f));
    spit(path(f), bytes.substr(0, bytes.size() - 4));
  }
  expectPlays({0, 1, 2}, {}, "version 1");
  const std::string bytes = slurp(path("000002_xyz.bin"));
  spit(path("000002_xyz.bin"), bytes + "1234");
  expectPlays({0, 1}, {"000002_xyz.bin", "longer than"}, "version 1, planes too long");
}

// ---------------------------------------------------------------------------------------------------------
// tricam-grab killed while recording the virtual rig (rendered as fast as possible, so the frame set
// numbers are the rendered frames'): every kill leaves a recording that plays to its last complete set,
// and that set is the one the virtual rig renders. The kill moments are random but tied to progress, so that
// they fall at the same places on a fast machine and under a sanitizer: once the index holds a random number
// (0–3) of complete sets, a random 0–400 ms later (the first run is killed before any set is complete).
TEST(RecordingCrash, TricamGrabKilledWhileRecordingPlaysToTheLastCompleteSet) {
  const std::string scene = kData + "/scenes/paper_fig7.yaml";
  std::mt19937 rng(4242);
  std::uniform_int_distribution<int> delay_ms(0, 400), sets_before(0, 3);
  sim::Scene sc = sim::Scene::load(scene);
  sim::VirtualRig vrig(sc, 2);
  std::size_t best = 0;
  for (int run = 0; run < 5; ++run) {
    const std::string dir = kTmp + "/damage_killed_" + std::to_string(run);
    fs::remove_all(dir);
    const int ms = delay_ms(rng);
    const int wait_sets = run == 0 ? -1 : sets_before(rng);
    SCOPED_TRACE("run " + std::to_string(run) + ", killed " + std::to_string(ms) + " ms after " +
                 std::to_string(std::max(wait_sets, 0)) + " complete sets");
    const std::string device = "virtual:" + scene + "?realtime=0";
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::execl(TRICAM_GRAB, TRICAM_GRAB, "--device", device.c_str(), "--frames", "1000", "--no-pcd", "--record",
              dir.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Wait (at most 60 s) until the index has `wait_sets` complete lines after its two header lines.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (wait_sets >= 0 && std::chrono::steady_clock::now() < deadline) {
      const std::string idx = fs::exists(dir + "/index.csv") ? slurp(dir + "/index.csv") : std::string();
      if (static_cast<int>(std::count(idx.begin(), idx.end(), '\n')) >= 2 + wait_sets) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "tricam-grab ended before the kill";

    if (!fs::exists(dir + "/index.csv")) {  // killed before the recording began: nothing was recorded
      std::size_t files = 0;
      if (fs::exists(dir))
        for (const auto& e : fs::directory_iterator(dir)) files += e.path().filename().string().find("_") == 6;
      EXPECT_EQ(files, 0u);
      continue;
    }
    // The complete sets are the index's complete lines.
    const std::string index = slurp(dir + "/index.csv");
    std::size_t lines = 0;
    for (char c : index) lines += c == '\n';
    ASSERT_GE(lines, 2u);
    const std::size_t complete = lines - 2;
    RecordingReader r(dir);
    std::printf("run %d: killed after %d ms, %zu complete frame sets%s%s\n", run, ms, complete,
                r.damage().empty() ? "" : "; ", r.damage().c_str());
    ASSERT_EQ(r.frames(), complete) << r.damage();
    if (!r.damage().empty()) {
      EXPECT_NE(r.damage().find("cut off"), std::string::npos) << r.damage();
      expectUserMessage(r.damage());
    }
    for (std::size_t k = 0; k < complete; ++k) ASSERT_NO_THROW(r.read(k)) << "frame set " << k;
    if (complete == 0) continue;
    best = std::max(best, complete);
    // The last complete set is the virtual rig's frame, bit for bit.
    const auto last = r.read(complete - 1);
    sim::FrameSet frame;
    vrig.render(static_cast<int>(complete - 1), frame);
    EXPECT_EQ(last->index, complete - 1);
    EXPECT_EQ(last->tof_timestamp, frame.tof_timestamp);
    const std::size_t n = frame.tof.size();
    EXPECT_EQ(std::memcmp(last->tof->x.data(), frame.tof.x.data(), n * 4), 0);
    EXPECT_EQ(std::memcmp(last->tof->y.data(), frame.tof.y.data(), n * 4), 0);
    EXPECT_EQ(std::memcmp(last->tof->z.data(), frame.tof.z.data(), n * 4), 0);
    EXPECT_EQ(last->tof->distance, frame.tof.distance);
    ASSERT_EQ(last->images.size(), frame.images.size());
    for (std::size_t c = 0; c < frame.images.size(); ++c)
      EXPECT_EQ(cv::norm(*last->images[c], frame.images[c], cv::NORM_INF), 0) << "camera " << c;
    // And the playback device delivers exactly the complete sets.
    const Outcome o = play(dir);
    EXPECT_EQ(o.device_stamps.size(), complete);
    for (const std::string& e : o.device_errors) EXPECT_NE(e.find("cut off"), std::string::npos) << e;
    fs::remove_all(dir);
  }
  EXPECT_GE(best, 1u) << "no run recorded a complete frame set: the kills came too early";
}

}  // namespace
