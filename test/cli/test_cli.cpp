// tricam::cli: the one-line messages the tools print for library exceptions, and integer options' range.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <pcl/exceptions.h>

#include <tricam/cli/cli.h>

namespace {

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return tricam::cli::errorMessage(e);
  }
  return "(nothing thrown)";
}

TEST(ErrorMessage, PclExceptionLosesSignatureAndLocation) {
  const std::string m = messageOf([] { PCL_THROW_EXCEPTION(pcl::IOException, "cloud.pcd: cannot open the file"); });
  EXPECT_EQ(m, "cloud.pcd: cannot open the file");
}

TEST(ErrorMessage, PclExceptionWithoutLocationLosesLeadingColon) {
  EXPECT_EQ(messageOf([] { throw pcl::IOException("rig.yaml: tof.height: missing"); }), "rig.yaml: tof.height: missing");
}

TEST(ErrorMessage, LeadingTagRemoved) {
  EXPECT_EQ(messageOf([] { throw pcl::IOException("[TricamGrabber] tape:0: unknown device"); }), "tape:0: unknown device");
  EXPECT_EQ(messageOf([] { throw std::runtime_error("[a b] kept: the tag has a space"); }), "[a b] kept: the tag has a space");
}

TEST(ErrorMessage, OpenCvExceptionKeepsOnlyItsDescription) {
  const std::string m = messageOf([] { cv::imwrite("plot.unknown_extension", cv::Mat(2, 2, CV_8UC1)); });
  EXPECT_EQ(m.rfind("OpenCV: ", 0), 0u) << m;
  EXPECT_EQ(m.find("loadsave"), std::string::npos) << m;
  EXPECT_EQ(m.find("in function"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
}

TEST(ErrorMessage, OneLine) {
  EXPECT_EQ(messageOf([] { throw std::runtime_error("first\nsecond\n"); }), "first; second");
  EXPECT_EQ(messageOf([] { throw std::runtime_error("scene.yaml: objects[2] in front of the camera: ok"); }),
            "scene.yaml: objects[2] in front of the camera: ok");
}

TEST(Args, IntegerOutOfRangeIsAUsageError) {
  const char* argv[] = {"tool", "--frames", "99999999999", "--k", "-3"};
  const tricam::cli::Args args(5, const_cast<char**>(argv), {}, {"frames", "k"});
  EXPECT_THROW(args.getInt("frames", 1), tricam::cli::UsageError);
  EXPECT_EQ(args.getInt("k", 1), -3);
}

}  // namespace
