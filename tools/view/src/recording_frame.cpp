// tricam-view — frames of a recording (see recording_frame.h).
#include <tricam/view/recording_frame.h>

#include <sys/stat.h>

#include <tricam/devices/recording.h>

namespace tricam::view {

namespace {
void split(const std::string& arg, std::string& dir, std::size_t& frame, bool& has_frame) {
  const auto hash = arg.rfind('#');
  has_frame = hash != std::string::npos;
  dir = has_frame ? arg.substr(0, hash) : arg;
  frame = 0;
  if (has_frame) {
    const std::string n = arg.substr(hash + 1);
    if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos)
      throw InputError(arg + ": expected DIR#N with a frame-set number N");
    frame = std::stoul(n);
  }
}
}  // namespace

bool isRecordingFrame(const std::string& arg) {
  // A recording directory with any suffix after '#': loadRecordingFrame reports a bad frame number.
  const std::string dir = arg.substr(0, arg.rfind('#'));
  struct stat st;
  return ::stat((dir + "/index.csv").c_str(), &st) == 0;
}

Cloud loadRecordingFrame(const std::string& arg, const FusionOptions& options, Rig& rig) {
  std::string dir;
  std::size_t frame;
  bool has_frame;
  split(arg, dir, frame, has_frame);
  RawFrameSet::ConstPtr set;
  try {
    RecordingReader reader(dir);
    if (frame >= reader.frames())
      throw InputError(arg + ": the recording has " + std::to_string(reader.frames()) + " complete frame sets");
    set = reader.read(frame);
    rig = reader.rig();
  } catch (const RecordingError& e) {
    throw InputError(arg + ": " + e.what());
  }
  Fuser fuser(rig, options);
  FusedFrame fused;
  fuser.allocate(fused);
  const XyzView xyz = set->tof->xyzView();
  std::vector<ImageView> images(rig.cameras.size());
  for (std::size_t c = 0; c < images.size(); ++c)
    if (set->images[c]) images[c] = imageView(*set->images[c]);
  try {
    fuser.checkInputs(xyz, images);
  } catch (const std::exception& e) {
    throw InputError(arg + ": " + e.what());
  }
  TofCues cues;
  cues.amplitude = set->tof->amplitude.data();
  cues.confidence = set->tof->confidence.data();
  fuser.fuse(xyz, images, fused, cues);
  Cloud c;
  c.path = arg;
  c.width = static_cast<std::uint32_t>(xyz.width);
  c.height = static_cast<std::uint32_t>(xyz.height);
  c.field_names = {"x", "y", "z", "rgba", "visible", "occluded", "source", "amplitude", "confidence", "mixed"};
  c.x.assign(set->tof->x.begin(), set->tof->x.end());
  c.y.assign(set->tof->y.begin(), set->tof->y.end());
  c.z.assign(set->tof->z.begin(), set->tof->z.end());
  c.rgba.assign(fused.rgba.begin(), fused.rgba.end());
  c.has_alpha = true;
  const std::size_t n = xyz.size();
  auto& vis = c.scalars["visible"];
  auto& occ = c.scalars["occluded"];
  auto& src = c.scalars["source"];
  auto& amp = c.scalars["amplitude"];
  auto& conf = c.scalars["confidence"];
  auto& mixed = c.scalars["mixed"];
  mixed.resize(n);
  vis.resize(n);
  occ.resize(n);
  src.resize(n);
  amp.resize(n);
  conf.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    vis[i] = fused.visible[i];
    occ[i] = fused.occluded[i];
    src[i] = fused.source[i];
    amp[i] = static_cast<float>((set->tof->amplitude[i] & 0x7FFF) >> 2);
    conf[i] = set->tof->confidence[i];
    mixed[i] = fused.mixed[i];
  }
  if (c.finiteCount() == 0) throw InputError(arg + ": no point of the frame set has a valid depth");
  return c;
}

Rig recordingRig(const std::string& arg) {
  std::string dir;
  std::size_t frame;
  bool has_frame;
  split(arg, dir, frame, has_frame);
  try {
    return RecordingReader(dir).rig();
  } catch (const RecordingError& e) {
    throw InputError(arg + ": " + e.what());
  }
}

}  // namespace tricam::view
