// Arrays that a parallel loop fills in full: allocated without being written first.
#pragma once

#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace sss {

// An allocator whose construction without a value leaves the element default-initialised (for
// numbers: unwritten), so that vector::resize allocates without a pass over the memory. For an
// array the worker threads then fill in full, the zeroing is a serial pass before the parallel one,
// and it is where the array's first-touch page faults fall, all on one thread.
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

template <class T>
using FilledLaterVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace sss
