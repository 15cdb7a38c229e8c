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

/// Cheap approximately normal draw (mean 0, variance 1): the sum of four 16-bit uniforms (Irwin–Hall),
/// for sensor noise where millions are drawn per frame. Support ±√12·… ≈ ±3.46σ.
inline float normalFast(std::uint64_t k) {
  const std::uint64_t h = mix(k);
  const float s = static_cast<float>((h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48));
  // mean 4·32767.5, variance 4·(65536² − 1)/12
  return (s - 131070.f) * (1.f / 37837.2f);
}

}  // namespace rnd
}  // namespace sim
}  // namespace tricam
