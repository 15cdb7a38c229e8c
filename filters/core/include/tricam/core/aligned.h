// tricam — cache-line aligned buffers for the kernels' inputs, outputs and workspaces.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace tricam {

/** \brief A std::allocator that aligns every block to kAlignment bytes (one cache line, and one AVX-512
 * vector). std::vector's own blocks are only 16-byte aligned (and large ones start 16 bytes into a page), so
 * every 64-byte access of a kernel would straddle two cache lines, which costs a second access each time. */
template <class T>
struct AlignedAllocator {
  using value_type = T;
  static constexpr std::size_t kAlignment = 64;

  AlignedAllocator() noexcept = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kAlignment)));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t(kAlignment)); }

  template <class U>
  bool operator==(const AlignedAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const AlignedAllocator<U>&) const noexcept {
    return false;
  }
};

/// A std::vector whose data() is 64-byte aligned.
template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

}  // namespace tricam
