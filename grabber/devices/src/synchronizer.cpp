// tricam — timestamp pairing of the ToF and colour streams (see synchronizer.h).
#include <tricam/devices/synchronizer.h>

#include <cmath>
#include <limits>

namespace tricam {

Synchronizer::Synchronizer(int colour_streams, double tolerance, std::size_t max_pending)
    : colour_(colour_streams),
      tolerance_(tolerance),
      max_pending_(max_pending < 1 ? 1 : max_pending),
      pending_(static_cast<std::size_t>(colour_streams) + 1),
      alive_(static_cast<std::size_t>(colour_streams) + 1, true),
      received_(static_cast<std::size_t>(colour_streams) + 1, 0),
      dropped_(static_cast<std::size_t>(colour_streams) + 1, 0),
      last_(static_cast<std::size_t>(colour_streams) + 1, -std::numeric_limits<double>::infinity()) {}

Synchronizer::Arrival Synchronizer::push(StreamFrame&& frame, double now, std::vector<MatchedSet>& out) {
  const int s = frame.stream;
  if (s < 0 || s > colour_) return Arrival::kAccepted;
  ++received_[s];
  auto& q = pending_[s];
  if (!alive_[s]) {  // a stream declared dead that comes back is taken again
    alive_[s] = true;
  }
  // Frames arrive in time order per stream: one that repeats the previous timestamp or goes back a little is
  // dropped; a large step back is the device's clock starting over, which later frames follow.
  Arrival arrival = Arrival::kAccepted;
  if (frame.timestamp == last_[s]) {
    ++dropped_[s];
    return Arrival::kRepeated;
  }
  if (frame.timestamp < last_[s]) {
    if (frame.timestamp >= last_[s] - kClockRestart) {
      ++dropped_[s];
      return Arrival::kLate;
    }
    dropped_[s] += q.size();
    q.clear();
    arrival = Arrival::kRestarted;
  }
  last_[s] = frame.timestamp;
  q.push_back(std::move(frame));
  // Bound every queue: with the ToF stream gone, colour frames would otherwise pile up.
  while (q.size() > 2 * max_pending_) {
    q.pop_front();
    ++dropped_[s];
  }
  drain(now, out);
  return arrival;
}

void Synchronizer::markDead(int stream, double now, std::vector<MatchedSet>& out) {
  if (stream < 1 || stream > colour_) return;
  alive_[stream] = false;
  dropped_[stream] += pending_[stream].size();
  pending_[stream].clear();
  drain(now, out);
}

void Synchronizer::drain(double now, std::vector<MatchedSet>& out) {
  auto& tofq = pending_[0];
  while (!tofq.empty()) {
    const double t = tofq.front().timestamp;
    bool wait = false, unpaired = false;
    std::vector<int> pick(static_cast<std::size_t>(colour_), -1);
    for (int c = 1; c <= colour_ && !unpaired; ++c) {
      if (!alive_[c]) continue;
      auto& q = pending_[c];
      while (!q.empty() && q.front().timestamp < t - tolerance_) {  // too old for this or any later ToF frame
        q.pop_front();
        ++dropped_[c];
      }
      int best = -1;
      for (int k = 0; k < static_cast<int>(q.size()); ++k) {
        const double d = std::abs(q[k].timestamp - t);
        if (q[k].timestamp > t + tolerance_) break;
        if (best < 0 || d < std::abs(q[best].timestamp - t)) best = k;
      }
      if (best >= 0) {
        // Final only if a frame at or after t has arrived: every later frame is farther away.
        if (q.back().timestamp >= t) pick[c - 1] = best;
        else wait = true;
      } else if (!q.empty()) {
        unpaired = true;  // the stream moved past t without a frame within the tolerance
      } else {
        wait = true;
      }
    }
    if (unpaired || (wait && tofq.size() > max_pending_)) {
      tofq.pop_front();
      ++dropped_[0];
      continue;
    }
    if (wait) break;
    MatchedSet m;
    m.tof = std::move(tofq.front());
    tofq.pop_front();
    m.images.resize(static_cast<std::size_t>(colour_));
    for (int c = 1; c <= colour_; ++c) {
      const int k = pick[c - 1];
      if (k < 0) continue;
      auto& q = pending_[c];
      m.images[c - 1] = std::move(q[k]);
      dropped_[c] += static_cast<std::uint64_t>(k);  // frames before the match will never be used
      q.erase(q.begin(), q.begin() + k + 1);
    }
    m.arrival = now;
    out.push_back(std::move(m));
  }
}

}  // namespace tricam
