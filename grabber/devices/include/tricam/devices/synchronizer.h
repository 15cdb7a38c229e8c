// tricam — pairing the ToF stream with the colour streams by timestamp (pure logic, no threads).
#pragma once
#include <cstdint>
#include <deque>
#include <vector>

#include <tricam/devices/device.h>

namespace tricam {

/// A ToF frame and, per colour camera c, its matched frame (image null if the camera is dead or absent).
struct MatchedSet {
  StreamFrame tof;
  std::vector<StreamFrame> images;
  double arrival = 0;  ///< steady-clock seconds when the set became complete (for latency statistics)
};

/** \brief Pairs each ToF frame with, for every live colour stream, the frame nearest in time within
 * `tolerance` seconds. Sets come out in ToF order. A ToF frame for which a live colour stream has already
 * moved past it without a match is dropped (unpaired); colour frames older than every pending ToF frame
 * by more than the tolerance are dropped (late); when more than `max_pending` ToF frames wait, the
 * oldest is dropped. Every drop is counted per stream. A dead stream is no longer waited for. */
class Synchronizer {
 public:
  /// What push() did with a frame whose timestamp is not after its stream's previous one.
  enum class Arrival {
    kAccepted,
    kRepeated,   ///< the same timestamp as the stream's previous frame: dropped
    kLate,       ///< before the previous frame's, by up to kClockRestart (out of order): dropped
    kRestarted,  ///< before the previous frame's by more than kClockRestart: the stream's clock restarted
                 ///< (device reset); its pending frames are dropped and pairing continues on the new clock
  };
  static constexpr double kClockRestart = 1.0;  ///< seconds

  Synchronizer(int colour_streams, double tolerance, std::size_t max_pending = 8);
  /// Adds a frame (stream 0 = ToF, c + 1 = colour camera c); appends completed sets to `out`.
  Arrival push(StreamFrame&& frame, double now, std::vector<MatchedSet>& out);
  /// The newest timestamp accepted on `stream` (−∞ before its first frame).
  double last(int stream) const { return last_[stream]; }
  /// Stream `s` (≥ 1) delivers no more: pending sets no longer wait for it. May complete sets.
  void markDead(int stream, double now, std::vector<MatchedSet>& out);
  bool alive(int stream) const { return alive_[stream]; }
  const std::vector<std::uint64_t>& received() const { return received_; }
  const std::vector<std::uint64_t>& dropped() const { return dropped_; }
  double tolerance() const { return tolerance_; }

 private:
  void drain(double now, std::vector<MatchedSet>& out);
  int colour_;
  double tolerance_;
  std::size_t max_pending_;
  std::vector<std::deque<StreamFrame>> pending_;  ///< per stream, in arrival (= time) order
  std::vector<bool> alive_;
  std::vector<std::uint64_t> received_, dropped_;
  std::vector<double> last_;  ///< per stream: the newest timestamp accepted
};

}  // namespace tricam
