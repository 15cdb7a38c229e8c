// Recordings: lossless round trip, crash safety (a cut-off index plays up to its last complete set), and
// errors that name the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <tricam/devices/recording.h>

namespace {

using namespace tricam;

const std::string kData = TRICAM_DATA_DIR;

std::string freshDir(const std::string& name) {
  const std::string d = std::string(TRICAM_TEST_TMP) + "/rec_" + name;
  std::system(("rm -rf '" + d + "'").c_str());
  return d;
}

RawFrameSet makeSet(const Rig& rig, std::uint64_t index, bool with_right = true) {
  RawFrameSet s;
  s.index = index;
  s.tof_timestamp = 0.1 * index + 1e-7;
  auto tof = std::make_shared<TofImage>();
  tof->resize(rig.tof.width, rig.tof.height);
  for (std::size_t i = 0; i < tof->size(); ++i) {
    tof->distance[i] = static_cast<std::uint16_t>((i * 37 + index) & 0xFFFC);
    tof->amplitude[i] = static_cast<std::uint16_t>((i * 11) & 0x7FFC);
    tof->confidence[i] = static_cast<std::uint16_t>(i * 13);
    tof->x[i] = 0.001f * static_cast<float>(i) / 3.f;
    tof->y[i] = i % 7 == 0 ? NAN : -0.5f + 1e-6f * i;
    tof->z[i] = 1.0f + 1e-7f * static_cast<float>(i * index);
  }
  s.tof = tof;
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    const bool present = c == 0 || with_right;
    if (present) {
      cv::Mat img(rig.cameras[c].model.height, rig.cameras[c].model.width, CV_8UC3);
      cv::randu(img, 0, 256);
      s.images.push_back(std::make_shared<const cv::Mat>(img));
      s.image_timestamps.push_back(s.tof_timestamp + 0.001 * (c + 1));
    } else {
      s.images.push_back(nullptr);
      s.image_timestamps.push_back(NAN);
    }
  }
  return s;
}

void expectSame(const RawFrameSet& a, const RawFrameSet& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.tof_timestamp, b.tof_timestamp);
  const std::size_t n = a.tof->size();
  EXPECT_EQ(std::memcmp(a.tof->x.data(), b.tof->x.data(), n * 4), 0);
  EXPECT_EQ(std::memcmp(a.tof->y.data(), b.tof->y.data(), n * 4), 0);
  EXPECT_EQ(std::memcmp(a.tof->z.data(), b.tof->z.data(), n * 4), 0);
  EXPECT_EQ(a.tof->distance, b.tof->distance);
  EXPECT_EQ(a.tof->amplitude, b.tof->amplitude);
  EXPECT_EQ(a.tof->confidence, b.tof->confidence);
  ASSERT_EQ(a.images.size(), b.images.size());
  for (std::size_t c = 0; c < a.images.size(); ++c) {
    ASSERT_EQ(!a.images[c], !b.images[c]) << "camera " << c;
    if (a.images[c]) {
      EXPECT_EQ(cv::norm(*a.images[c], *b.images[c], cv::NORM_INF), 0) << "camera " << c;
      EXPECT_EQ(a.image_timestamps[c], b.image_timestamps[c]);
    } else {
      EXPECT_TRUE(std::isnan(b.image_timestamps[c]));
    }
  }
}

TEST(Recording, RoundTripIsBitExact) {
  const Rig rig = Rig::load(kData + "/rigs/tricam.yaml");
  const std::string dir = freshDir("roundtrip");
  std::vector<RawFrameSet> sets;
  {
    RecordingWriter w(dir, rig);
    for (int k = 0; k < 3; ++k) {
      sets.push_back(makeSet(rig, k, k != 1));  // set 1 lacks the right image
      w.write(sets.back());
    }
    EXPECT_EQ(w.written(), 3u);
  }
  RecordingReader r(dir);
  ASSERT_EQ(r.frames(), 3u);
  EXPECT_TRUE(r.damage().empty());
  EXPECT_EQ(r.rig().cameras.size(), 2u);
  for (int k = 0; k < 3; ++k) expectSame(sets[k], *r.read(k));
  RecordingReader pre(dir, true);
  expectSame(sets[2], *pre.read(2));
}

TEST(Recording, NeverOverwritesARecording) {
  const Rig rig = Rig::load(kData + "/rigs/tricam.yaml");
  const std::string dir = freshDir("exists");
  { RecordingWriter w(dir, rig); }
  try {
    RecordingWriter again(dir, rig);
    FAIL() << "a second writer must refuse the directory";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find(dir), std::string::npos);
  }
}

TEST(Recording, WriterRefusesAnIndexThatDoesNotIncrease) {
  const Rig rig = Rig::load(kData + "/rigs/tricam.yaml");
  const std::string dir = freshDir("order");
  RecordingWriter w(dir, rig);
  w.write(makeSet(rig, 3));
  for (std::uint64_t k : {3u, 2u}) {
    try {
      w.write(makeSet(rig, k));
      FAIL() << "frame set " << k << " after 3 must be refused";
    } catch (const RecordingError& e) {
      EXPECT_NE(std::string(e.what()).find("frame set " + std::to_string(k) + " after frame set 3"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(w.written(), 1u);
  w.write(makeSet(rig, 5));
  RecordingReader r(dir);
  ASSERT_EQ(r.frames(), 2u);
  EXPECT_TRUE(r.damage().empty()) << r.damage();
}

TEST(Recording, CutOffIndexPlaysUpToTheLastCompleteSet) {
  const Rig rig = Rig::load(kData + "/rigs/tricam.yaml");
  const std::string dir = freshDir("cut");
  {
    RecordingWriter w(dir, rig);
    for (int k = 0; k < 3; ++k) w.write(makeSet(rig, k));
  }
  // Simulate a crash while the last index line was being written.
  std::ifstream in(dir + "/index.csv");
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  all.resize(all.size() - 10);
  std::ofstream(dir + "/index.csv", std::ios::trunc) << all;
  RecordingReader r(dir);
  EXPECT_EQ(r.frames(), 2u);
  EXPECT_NE(r.damage().find("truncated"), std::string::npos) << r.damage();
  EXPECT_NE(r.damage().find("index.csv"), std::string::npos) << r.damage();
}

TEST(Recording, MissingOrCorruptFilesAreNamed) {
  const Rig rig = Rig::load(kData + "/rigs/tricam.yaml");
  const std::string dir = freshDir("corrupt");
  {
    RecordingWriter w(dir, rig);
    for (int k = 0; k < 2; ++k) w.write(makeSet(rig, k));
  }
  std::ofstream(dir + "/000001_left.png", std::ios::trunc) << "not a png";
  RecordingReader r(dir);
  EXPECT_NO_THROW(r.read(0));
  try {
    r.read(1);
    FAIL();
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("000001_left.png"), std::string::npos) << e.what();
  }
  std::remove((dir + "/rig.yaml").c_str());
  try {
    RecordingReader bad(dir);
    FAIL();
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("rig.yaml"), std::string::npos) << e.what();
  }
  try {
    RecordingReader none(std::string(TRICAM_TEST_TMP) + "/no_such_recording");
    FAIL();
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_recording"), std::string::npos) << e.what();
  }
}

}  // namespace
