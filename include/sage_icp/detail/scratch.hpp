// Storage that a pipeline stage keeps from frame to frame only to reuse it: a cache, not state.
// A copy of the stage starts with fresh storage of its own, so a type that refers into itself (a
// k-d tree over its own points) never refers into another object; a move takes the storage along.
#pragma once

#include <memory>

namespace sage_icp::detail {

template <class T>
class Scratch {
  public:
    Scratch() = default;
    Scratch(const Scratch &) {}
    Scratch &operator=(const Scratch &) { return *this; }
    Scratch(Scratch &&) noexcept = default;
    Scratch &operator=(Scratch &&) noexcept = default;

    /// The storage, created on first use.
    T &operator*() {
        if (!value_) value_ = std::make_unique<T>();
        return *value_;
    }

  private:
    std::unique_ptr<T> value_;
};

}  // namespace sage_icp::detail
