#pragma once
/// @file indirect.hpp
/// A value kept on the heap behind a pointer, copied as a value: what lets a public class hold
/// scratch whose type only the library's sources define (the solver's factorizations, the
/// kernel's arrays), so that those types and their headers stay out of the installed API. The
/// shape of C++26's std::indirect (P3019), without its moved-from empty state: a move is a copy,
/// so an Indirect always holds a value and a workspace moved from still works.
///
/// The owner must declare its special members and define them where T is complete (its .cpp):
/// Indirect's are instantiated there, not in the owner's users.

#include <memory>

namespace wvs::detail {

template <class T>
class Indirect {
 public:
  Indirect() : value_(std::make_unique<T>()) {}
  Indirect(const Indirect& other) : value_(std::make_unique<T>(*other.value_)) {}
  /// Assigns the value in place: no allocation when T's own assignment makes none.
  Indirect& operator=(const Indirect& other) {
    if (this != &other) *value_ = *other.value_;
    return *this;
  }
  ~Indirect() = default;

  T& operator*() { return *value_; }
  const T& operator*() const { return *value_; }
  T* operator->() { return value_.get(); }
  const T* operator->() const { return value_.get(); }

 private:
  std::unique_ptr<T> value_;
};

}  // namespace wvs::detail
