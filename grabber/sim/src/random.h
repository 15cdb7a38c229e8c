// tricam — virtual rig: counter-based random numbers. Every draw is a pure function of (seed, frame, pixel,
// stream), so frames are byte-identical for a seed whatever the number of threads or the render order.
#pragma once
#include <cmath>
#include <cstdint>

namespace tricam {
namespace sim {
namespace rnd {

inline std::uint64_t mix(std::uint64_t z) {  // splitmix64 finalizer
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// The per-(seed, frame, stream) part of a key, hoisted out of pixel loops; key = at(frameKey(…), index).
inline std::uint64_t frameKey(std::uint64_t seed, std::uint64_t frame, std::uint64_t stream) {
  return mix(mix(seed ^ (stream * 0xD1B54A32D192ED03ull)) ^ frame);
}
inline std::uint64_t at(std::uint64_t frame_key, std::uint64_t index) { return mix(frame_key ^ index); }
inline std::uint64_t key(std::uint64_t seed, std::uint64_t frame, std::uint64_t index, std::uint64_t stream) {
  return at(frameKey(seed, frame, stream), index);
}

/// Uniform in (0, 1).
inline double uniform(std::uint64_t k) { return (static_cast<double>(k >> 11) + 0.5) * (1.0 / 9007199254740992.0); }

/// Standard normal (Box–Muller on two draws of the same key).
inline double normal(std::uint64_t k) {
  const double u1 = uniform(k), u2 = uniform(mix(k));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

/// Standard-normal quantiles at (k + ½) / 4096: a 64-bit hash gives five normal draws by table lookup
/// (12 bits each), for the CCD's per-pixel noise where one hash per pixel must serve three channels.
struct NormalTable {
  float q[4096];
  NormalTable() {
    for (int k = 0; k < 4096; ++k) {
      // Inverse normal CDF by bisection on erfc (once, at start-up).
      const double p = (k + 0.5) / 4096.0;
      double lo = -10, hi = 10;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      q[k] = static_cast<float>(0.5 * (lo + hi));
    }
  }
};
inline const NormalTable& normalTable() {
  static const NormalTable t;
  return t;
}

}  // namespace rnd
}  // namespace sim
}  // namespace tricam
