// Arrays whose elements are left unset when they are made, for arrays that a parallel loop
// fills at once: the loop's threads then take the first touch of the pages (page faults),
// which a value-initialising resize takes alone, serially, before the loop.
#pragma once
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace protogal {

/// std::allocator, except that it default-initialises (for a double: leaves unset) where a
/// vector would value-initialise (set to zero).
template <class T>
struct FilledLaterAllocator : std::allocator<T> {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = FilledLaterAllocator<U>;
  };
  FilledLaterAllocator() = default;
  template <class U>
  FilledLaterAllocator(const FilledLaterAllocator<U>&) noexcept {}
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
using FilledLater = std::vector<T, FilledLaterAllocator<T>>;

}  // namespace protogal
