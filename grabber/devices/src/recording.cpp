// tricam — recordings (format in recording.h).
#include <tricam/devices/recording.h>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

namespace tricam {

namespace {

// Version 2 appends a CRC-32 of the planes to NNNNNN_xyz.bin; version 1 (no CRC) is still read.
const char* kMagic = "# tricam recording 2";
const char* kMagicV1 = "# tricam recording 1";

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

/// CRC-32 (IEEE 802.3, as zlib's crc32) of `n` bytes, continuing from `crc`.
std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t n) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

/// Reads an image; a file OpenCV cannot decode (or throws on) is reported as unreadable, naming the file.
cv::Mat readImage(const std::string& path, int flags) {
  cv::Mat m;
  try {
    m = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw RecordingError(path + ": unreadable (" + e.err + ")");
  }
  if (m.empty()) throw RecordingError(path + (exists(path) ? ": unreadable (damaged or not an image)" : ": missing"));
  return m;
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
  rig_.save(dir + "/.tmp_rig.yaml");
  commit(dir + "/.tmp_rig.yaml", dir + "/rig.yaml");
  index_.open(dir + "/index.csv", std::ios::out | std::ios::trunc);
  if (!index_) throw RecordingError(dir + "/index.csv: cannot create the index");
  index_ << kMagic << "\n# frame,tof_timestamp,range_m";
  for (const auto& c : rig_.cameras) index_ << "," << c.name << "_timestamp";
  index_ << "\n";
  index_.flush();
}

void RecordingWriter::write(const RawFrameSet& set) {
  if (!set.tof) throw RecordingError(dir_ + ": frame set " + std::to_string(set.index) + " has no ToF frame");
  // The reader stops at an index that does not increase, and its files would replace recorded ones.
  if (written_ > 0 && set.index <= last_index_)
    throw RecordingError(dir_ + ": frame set " + std::to_string(set.index) + " after frame set " +
                         std::to_string(last_index_) + ": the indices of a recording must increase");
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
    std::uint32_t crc = crc32(0, t.x.data(), n * sizeof(float));
    crc = crc32(crc, t.y.data(), n * sizeof(float));
    crc = crc32(crc, t.z.data(), n * sizeof(float));
    const unsigned char trailer[4] = {static_cast<unsigned char>(crc), static_cast<unsigned char>(crc >> 8),
                                      static_cast<unsigned char>(crc >> 16), static_cast<unsigned char>(crc >> 24)};
    const bool ok = std::fwrite(t.x.data(), sizeof(float), n, f) == n && std::fwrite(t.y.data(), sizeof(float), n, f) == n &&
                    std::fwrite(t.z.data(), sizeof(float), n, f) == n && std::fwrite(trailer, 1, 4, f) == 4;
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
  last_index_ = set.index;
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
  if (!nextLine(line, complete) || !complete || (line != kMagic && line != kMagicV1))
    throw RecordingError(dir + "/index.csv: line 1: expected '" + std::string(kMagic) + "'");
  xyz_crc_ = line == kMagic;
  const std::string columns = "# frame,tof_timestamp,range_m";
  if (!nextLine(line, complete) || !complete || line.rfind(columns, 0) != 0)
    throw RecordingError(dir + "/index.csv: line 2: expected the column header '" + columns + ",…'");
  {
    // The rig's cameras must be the ones the index has columns for (a rig.yaml cut short lists fewer).
    std::string expected, listed;
    for (const auto& c : rig_.cameras) {
      expected += "," + c.name + "_timestamp";
      listed += (listed.empty() ? "" : ", ") + c.name;
    }
    if (line.substr(columns.size()) != expected)
      throw RecordingError(dir + "/index.csv: line 2: the columns '" + line.substr(columns.size() + 1) +
                           "' do not match the cameras of " + dir + "/rig.yaml (" + listed + ")");
  }
  const std::size_t fields = 3 + rig_.cameras.size();
  std::set<std::uint64_t> listed;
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
    if (!entries_.empty() && e.index <= entries_.back().index) {
      damage_ = dir + "/index.csv: line " + std::to_string(line_no) + ": frame set " + std::to_string(e.index) +
                (listed.count(e.index) ? " is listed twice" : " comes after frame set " + std::to_string(entries_.back().index) +
                                                                   " (out of order)") +
                "; playback stops after frame set " + std::to_string(entries_.size());
      break;
    }
    listed.insert(e.index);
    entries_.push_back(std::move(e));
  }
  if (damage_.empty()) {
    // Files of a frame set after the index's last line (or half-written ones) mean the recording was cut off
    // while that set was being written.
    std::set<std::string> later;
    if (DIR* d = ::opendir(dir.c_str())) {
      while (const dirent* ent = ::readdir(d)) {
        const std::string name = ent->d_name;
        const bool tmp = name.rfind(".tmp_", 0) == 0;
        const std::string base = tmp ? name.substr(5) : name;
        if (base.size() < 8 || base[6] != '_' || base.find_first_not_of("0123456789") != 6) continue;
        if (tmp || entries_.empty() || std::stoull(base.substr(0, 6)) > entries_.back().index) later.insert(name);
      }
      ::closedir(d);
    }
    if (!later.empty())
      damage_ = dir + "/" + *later.begin() + ": " +
                (later.begin()->rfind(".tmp_", 0) == 0 ? "a half-written file" : "a frame set's file with no line in index.csv") +
                (later.size() > 1 ? " (and " + std::to_string(later.size() - 1) + " more)" : "") +
                ": the recording was cut off while writing; playback stops after frame set " + std::to_string(entries_.size());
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
    const cv::Mat m = readImage(path, cv::IMREAD_UNCHANGED);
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
    if (!f) throw RecordingError(path + (exists(path) ? ": unreadable" : ": missing"));
    const std::size_t n = tof->size();
    const std::size_t expected = 3 * n * sizeof(float) + (xyz_crc_ ? 4 : 0);
    unsigned char trailer[4] = {0, 0, 0, 0};
    bool ok = std::fread(tof->x.data(), sizeof(float), n, f) == n && std::fread(tof->y.data(), sizeof(float), n, f) == n &&
              std::fread(tof->z.data(), sizeof(float), n, f) == n && (!xyz_crc_ || std::fread(trailer, 1, 4, f) == 4);
    const bool longer = ok && std::fgetc(f) != EOF;
    std::fclose(f);
    if (!ok || longer)
      throw RecordingError(path + ": " + (ok ? "longer" : "shorter") + " than the " + std::to_string(expected) +
                           " bytes of " + std::to_string(w) + "x" + std::to_string(h) + " x, y, z planes" +
                           (xyz_crc_ ? " and their CRC-32" : ""));
    if (xyz_crc_) {
      std::uint32_t crc = crc32(0, tof->x.data(), n * sizeof(float));
      crc = crc32(crc, tof->y.data(), n * sizeof(float));
      crc = crc32(crc, tof->z.data(), n * sizeof(float));
      const std::uint32_t stored = trailer[0] | trailer[1] << 8 | trailer[2] << 16 | static_cast<std::uint32_t>(trailer[3]) << 24;
      if (crc != stored) throw RecordingError(path + ": damaged (the planes' CRC-32 does not match the stored one)");
    }
  }
  set->tof = tof;
  set->images.resize(rig_.cameras.size());
  set->image_timestamps = e.image_timestamps;
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
    if (!std::isfinite(e.image_timestamps[c])) continue;
    const std::string path = dir_ + "/" + frameName(e.index, rig_.cameras[c].name + ".png");
    cv::Mat m = readImage(path, cv::IMREAD_COLOR);
    if (m.cols != rig_.cameras[c].model.width || m.rows != rig_.cameras[c].model.height)
      throw RecordingError(path + ": image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + ", the rig expects " +
                           std::to_string(rig_.cameras[c].model.width) + "x" + std::to_string(rig_.cameras[c].model.height));
    set->images[c] = std::make_shared<const cv::Mat>(std::move(m));
  }
  return set;
}

}  // namespace tricam
