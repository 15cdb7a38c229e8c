// tricam — recordings (format in recording.h).
#include <tricam/devices/recording.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

namespace tricam {

namespace {

const char* kMagic = "# tricam recording 1";

std::string frameName(std::uint64_t index, const std::string& what) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06llu_", static_cast<unsigned long long>(index));
  return buf + what;
}

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

void makeDirs(const std::string& dir) {
  std::string partial;
  std::stringstream ss(dir);
  std::string part;
  if (!dir.empty() && dir[0] == '/') partial = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    partial += part + "/";
    if (::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST)
      throw RecordingError(dir + ": cannot create the directory (" + std::strerror(errno) + ")");
  }
}

/// Flushes a written file to disk, then gives it its final name (so a reader never sees half a file).
void commit(const std::string& tmp, const std::string& final_path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  if (fd < 0) throw RecordingError(tmp + ": cannot reopen to flush (" + std::strerror(errno) + ")");
  ::fsync(fd);
  ::close(fd);
  if (std::rename(tmp.c_str(), final_path.c_str()) != 0)
    throw RecordingError(final_path + ": cannot rename from " + tmp + " (" + std::strerror(errno) + ")");
}

void writePng(const std::string& dir, const std::string& name, const cv::Mat& m) {
  const std::string tmp = dir + "/.tmp_" + name, path = dir + "/" + name;
  if (!cv::imwrite(tmp, m)) throw RecordingError(path + ": cannot write the image");
  commit(tmp, path);
}

std::string formatDouble(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
RecordingWriter::RecordingWriter(const std::string& dir, const Rig& rig) : dir_(dir), rig_(rig) {
  if (exists(dir + "/index.csv"))
    throw RecordingError(dir + ": already holds a recording (index.csv); choose a new directory");
  makeDirs(dir);
  rig_.save(dir + "/rig.yaml");
  index_.open(dir + "/index.csv", std::ios::out | std::ios::trunc);
  if (!index_) throw RecordingError(dir + "/index.csv: cannot create the index");
  index_ << kMagic << "\n# frame,tof_timestamp,range_m";
  for (const auto& c : rig_.cameras) index_ << "," << c.name << "_timestamp";
  index_ << "\n";
  index_.flush();
}

void RecordingWriter::write(const RawFrameSet& set) {
  if (!set.tof) throw RecordingError(dir_ + ": frame set " + std::to_string(set.index) + " has no ToF frame");
  const TofImage& t = *set.tof;
  if (t.width != rig_.tof.width || t.height != rig_.tof.height)
    throw RecordingError(dir_ + ": frame set " + std::to_string(set.index) + ": ToF frame is " + std::to_string(t.width) +
                         "x" + std::to_string(t.height) + ", the rig expects " + std::to_string(rig_.tof.width) + "x" +
                         std::to_string(rig_.tof.height));
  const int w = t.width, h = t.height;
  writePng(dir_, frameName(set.index, "distance.png"), cv::Mat(h, w, CV_16UC1, const_cast<std::uint16_t*>(t.distance.data())));
  writePng(dir_, frameName(set.index, "amplitude.png"), cv::Mat(h, w, CV_16UC1, const_cast<std::uint16_t*>(t.amplitude.data())));
  writePng(dir_, frameName(set.index, "confidence.png"), cv::Mat(h, w, CV_16UC1, const_cast<std::uint16_t*>(t.confidence.data())));
  {
    const std::string name = frameName(set.index, "xyz.bin"), tmp = dir_ + "/.tmp_" + name;
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw RecordingError(dir_ + "/" + name + ": cannot create (" + std::strerror(errno) + ")");
    const std::size_t n = t.size();
    const bool ok = std::fwrite(t.x.data(), sizeof(float), n, f) == n && std::fwrite(t.y.data(), sizeof(float), n, f) == n &&
                    std::fwrite(t.z.data(), sizeof(float), n, f) == n;
    if (std::fclose(f) != 0 || !ok) throw RecordingError(dir_ + "/" + name + ": write failed");
    commit(tmp, dir_ + "/" + name);
  }
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
    if (c < set.images.size() && set.images[c] && !set.images[c]->empty())
      writePng(dir_, frameName(set.index, rig_.cameras[c].name + ".png"), *set.images[c]);
  }
  index_ << set.index << "," << formatDouble(set.tof_timestamp) << "," << formatDouble(t.range_m);
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
    const bool present = c < set.images.size() && set.images[c] && !set.images[c]->empty();
    index_ << "," << formatDouble(present && c < set.image_timestamps.size() ? set.image_timestamps[c]
                                                                              : std::numeric_limits<double>::quiet_NaN());
  }
  index_ << "\n";
  index_.flush();
  if (!index_) throw RecordingError(dir_ + "/index.csv: write failed");
  ++written_;
}

// ---------------------------------------------------------------------------------------------------------
RecordingReader::RecordingReader(const std::string& dir, bool preload) : dir_(dir) {
  if (!exists(dir + "/index.csv")) throw RecordingError(dir + ": not a recording (no index.csv)");
  try {
    rig_ = Rig::load(dir + "/rig.yaml");
  } catch (const std::exception& e) {
    throw RecordingError(std::string("recording ") + dir + ": " + e.what());
  }
  std::ifstream in(dir + "/index.csv", std::ios::binary);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t pos = 0, line_no = 0;
  auto nextLine = [&](std::string& line, bool& complete) {
    if (pos >= content.size()) return false;
    const std::size_t nl = content.find('\n', pos);
    complete = nl != std::string::npos;
    line = content.substr(pos, complete ? nl - pos : std::string::npos);
    pos = complete ? nl + 1 : content.size();
    ++line_no;
    return true;
  };
  std::string line;
  bool complete = false;
  if (!nextLine(line, complete) || line != kMagic)
    throw RecordingError(dir + "/index.csv: line 1: expected '" + std::string(kMagic) + "'");
  if (!nextLine(line, complete) || line.rfind("# frame,tof_timestamp,range_m", 0) != 0)
    throw RecordingError(dir + "/index.csv: line 2: expected the column header '# frame,tof_timestamp,range_m,…'");
  const std::size_t fields = 3 + rig_.cameras.size();
  while (nextLine(line, complete)) {
    if (line.empty() && complete) continue;
    std::vector<std::string> parts;
    std::stringstream ss(line);
    std::string p;
    while (std::getline(ss, p, ',')) parts.push_back(p);
    if (!complete || parts.size() != fields) {
      damage_ = dir + "/index.csv: line " + std::to_string(line_no) + ": " +
                (!complete ? "truncated (no end of line)" : "expected " + std::to_string(fields) + " fields, got " +
                                                               std::to_string(parts.size())) +
                "; playback stops after frame set " + std::to_string(entries_.size());
      break;
    }
    Entry e;
    try {
      std::size_t used = 0;
      e.index = std::stoull(parts[0], &used);
      if (used != parts[0].size()) throw std::invalid_argument("index");
      e.tof_timestamp = std::stod(parts[1]);
      e.range_m = std::stod(parts[2]);
      for (std::size_t c = 0; c < rig_.cameras.size(); ++c) e.image_timestamps.push_back(std::stod(parts[3 + c]));
    } catch (const std::exception&) {
      damage_ = dir + "/index.csv: line " + std::to_string(line_no) + ": malformed numbers; playback stops after frame set " +
                std::to_string(entries_.size());
      break;
    }
    entries_.push_back(std::move(e));
  }
  if (preload) {
    cache_.resize(entries_.size());
    for (std::size_t k = 0; k < entries_.size(); ++k) cache_[k] = decode(entries_[k]);
  }
}

RawFrameSet::ConstPtr RecordingReader::read(std::size_t k) const {
  if (k >= entries_.size())
    throw RecordingError(dir_ + ": frame set " + std::to_string(k) + " requested, the recording has " +
                         std::to_string(entries_.size()));
  if (!cache_.empty()) return cache_[k];
  return decode(entries_[k]);
}

RawFrameSet::ConstPtr RecordingReader::decode(const Entry& e) const {
  auto set = std::make_shared<RawFrameSet>();
  set->index = e.index;
  set->tof_timestamp = e.tof_timestamp;
  auto tof = std::make_shared<TofImage>();
  const int w = rig_.tof.width, h = rig_.tof.height;
  tof->resize(w, h);
  tof->range_m = e.range_m;
  auto read16 = [&](const std::string& what, AlignedVector<std::uint16_t>& dst) {
    const std::string path = dir_ + "/" + frameName(e.index, what);
    const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (m.empty()) throw RecordingError(path + ": missing or unreadable");
    if (m.type() != CV_16UC1 || m.cols != w || m.rows != h)
      throw RecordingError(path + ": expected a " + std::to_string(w) + "x" + std::to_string(h) + " 16-bit image");
    std::memcpy(dst.data(), m.ptr<std::uint16_t>(0), dst.size() * sizeof(std::uint16_t));
  };
  read16("distance.png", tof->distance);
  read16("amplitude.png", tof->amplitude);
  read16("confidence.png", tof->confidence);
  {
    const std::string path = dir_ + "/" + frameName(e.index, "xyz.bin");
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw RecordingError(path + ": missing or unreadable");
    const std::size_t n = tof->size();
    const bool ok = std::fread(tof->x.data(), sizeof(float), n, f) == n && std::fread(tof->y.data(), sizeof(float), n, f) == n &&
                    std::fread(tof->z.data(), sizeof(float), n, f) == n;
    std::fclose(f);
    if (!ok) throw RecordingError(path + ": truncated (expected " + std::to_string(3 * n * sizeof(float)) + " bytes)");
  }
  set->tof = tof;
  set->images.resize(rig_.cameras.size());
  set->image_timestamps = e.image_timestamps;
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
    if (!std::isfinite(e.image_timestamps[c])) continue;
    const std::string path = dir_ + "/" + frameName(e.index, rig_.cameras[c].name + ".png");
    cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
    if (m.empty()) throw RecordingError(path + ": missing or unreadable");
    if (m.cols != rig_.cameras[c].model.width || m.rows != rig_.cameras[c].model.height)
      throw RecordingError(path + ": image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + ", the rig expects " +
                           std::to_string(rig_.cameras[c].model.width) + "x" + std::to_string(rig_.cameras[c].model.height));
    set->images[c] = std::make_shared<const cv::Mat>(std::move(m));
  }
  return set;
}

}  // namespace tricam
