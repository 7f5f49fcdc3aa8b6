#pragma once
// Buffers kept per thread from frame to frame: in this VM a fresh large
// buffer is mmapped and page-faulted anew on every frame, so a thread hands
// out its previous frame's object again once nobody holds it any more.
#include <memory>

namespace semloc {

/// `spare` itself when this thread's `spare` is its only holder (the previous
/// frame's object, pages kept; its contents are the caller's to overwrite),
/// else a new default-constructed T, kept in `spare` from now on. Pass a
/// thread_local shared_ptr.
template <class T>
std::shared_ptr<T> reuseSpare(std::shared_ptr<T>& spare) {
  if (!spare || spare.use_count() != 1) spare = std::make_shared<T>();
  return spare;
}

}  // namespace semloc
