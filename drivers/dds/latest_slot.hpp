#pragma once
// The newest value from one producer thread to one consumer thread (hal/triple_buffer.hpp):
// publish() and read() are wait-free, noexcept, allocation-free and lock-free (one atomic
// exchange each); no value is ever read while it is written. Overflow policy: a value the
// consumer has not read is replaced by a newer one (latest wins). Unlike TripleBuffer::read,
// read() keeps returning the newest value after it was taken (false only before the first).
#include "hal/triple_buffer.hpp"

namespace omav::dds {

template <class T>
class LatestSlot {
 public:
  /// Producer: makes v the newest value.
  void publish(const T& v) noexcept { buf_.write(v); }
  /// Consumer: the newest value published so far (false if none ever was).
  bool read(T& out) noexcept {
    if (buf_.update()) has_ = true;
    if (!has_) return false;
    out = buf_.front();
    return true;
  }

 private:
  hal::TripleBuffer<T> buf_;
  bool has_{false};  // consumer's
};

}  // namespace omav::dds
