// tricam — recordings: a documented, lossless, crash-safe on-disk format for frame sets.
//
// A recording is a directory:
//   rig.yaml                 the rig calibration (Rig::save)
//   index.csv                "# tricam recording 2" then "# frame,tof_timestamp,range_m,<camera>_timestamp…"
//                            then one line per complete frame set: index, ToF stamp, range, one stamp per camera
//                            ("nan" where a camera delivered no image for that set)
//   NNNNNN_distance.png      16-bit PNG, the SR4000's raw distance
//   NNNNNN_amplitude.png     16-bit PNG, raw amplitude (value << 2, bit 15 = saturated)
//   NNNNNN_confidence.png    16-bit PNG
//   NNNNNN_xyz.bin           x, y, z planes of float32 little-endian (width × height each): the device's points,
//                            bit-exact (they cannot be recomputed from distance for real hardware), then the
//                            CRC-32 of the three planes (4 bytes, little-endian; absent in version 1 recordings)
//   NNNNNN_<camera>.png      8-bit BGR PNG per colour camera present in the set
// Crash safety: rig.yaml and every file of a set are written to a temporary name, flushed and renamed, and only
// then is the set's index line appended and flushed. A recording cut off mid-write therefore plays back up to
// its last complete frame set; the reader reports where and why it stopped (a truncated or out-of-order index
// line, files of a set the index does not list, a damaged file).
#pragma once
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <tricam/devices/device.h>
#include <tricam/core/rig.h>

namespace tricam {

/** \brief A synchronised frame set: the ToF frame and one image per rig colour camera (null where that camera
 * delivered none), with their timestamps (NaN for a missing image). */
struct RawFrameSet {
  using Ptr = std::shared_ptr<RawFrameSet>;
  using ConstPtr = std::shared_ptr<const RawFrameSet>;
  std::uint64_t index = 0;
  double tof_timestamp = 0;
  std::shared_ptr<const TofImage> tof;
  std::vector<std::shared_ptr<const cv::Mat>> images;
  std::vector<double> image_timestamps;
};

class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes a recording. Not thread-safe: one writer per directory, one thread.
class RecordingWriter {
 public:
  /// Creates `dir` (and parents) if needed and writes rig.yaml and the index header. Throws RecordingError
  /// if `dir` already holds a recording (nothing recorded is ever overwritten).
  RecordingWriter(const std::string& dir, const Rig& rig);
  /// Writes a frame set; its index must be greater than the previous set's (throws RecordingError otherwise).
  void write(const RawFrameSet& set);
  std::size_t written() const { return written_; }
  const std::string& directory() const { return dir_; }

 private:
  std::string dir_;
  Rig rig_;
  std::ofstream index_;
  std::size_t written_ = 0;
  std::uint64_t last_index_ = 0;
};

/// Reads a recording; frame sets are decoded on demand (or all at open with `preload`).
class RecordingReader {
 public:
  /// Reads rig.yaml and index.csv. Throws RecordingError naming the file when the rig or the index header is
  /// missing or malformed, or the header's cameras are not the rig's. A damaged tail (a truncated, repeated
  /// or out-of-order index line, files of a set the index does not list) is not an error here: frames() stops
  /// before it and damage() says what was found.
  explicit RecordingReader(const std::string& dir, bool preload = false);
  const Rig& rig() const { return rig_; }
  std::size_t frames() const { return entries_.size(); }
  /// ToF timestamp of frame set k from the index (no decoding).
  double timestamp(std::size_t k) const { return entries_.at(k).tof_timestamp; }
  /// Decodes frame set k (0 ≤ k < frames()). Throws RecordingError naming the file that is missing or
  /// unreadable, or whose size disagrees with the rig.
  RawFrameSet::ConstPtr read(std::size_t k) const;
  /// Empty, or a description of the damage after the last complete frame set.
  const std::string& damage() const { return damage_; }
  const std::string& directory() const { return dir_; }

 private:
  struct Entry {
    std::uint64_t index;
    double tof_timestamp, range_m;
    std::vector<double> image_timestamps;
  };
  RawFrameSet::ConstPtr decode(const Entry& e) const;
  std::string dir_;
  Rig rig_;
  std::vector<Entry> entries_;
  std::vector<RawFrameSet::ConstPtr> cache_;
  std::string damage_;
  bool xyz_crc_ = true;  ///< the xyz files end with a CRC-32 (version 2)
};

}  // namespace tricam
