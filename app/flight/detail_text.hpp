#pragma once
// Fixed-buffer text for command replies and refusal reasons in the real-time threads: no heap,
// no locale, no stdio (std::to_chars). Truncates at the buffer's end, always NUL-terminated.
#include <charconv>
#include <cstddef>
#include <cstring>

namespace omav::flight {

class DetailText {
 public:
  DetailText(char* out, std::size_t size) noexcept : out_(out), size_(size) {
    if (size_ > 0) out_[0] = '\0';
  }
  DetailText& add(const char* s) noexcept {
    while (s != nullptr && *s != '\0' && len_ + 1 < size_) out_[len_++] = *s++;
    terminate();
    return *this;
  }
  /// Fixed notation with `decimals` digits ("nan"/"inf" as such; |x| ≥ 1e15: scientific).
  DetailText& add(double x, int decimals = 3) noexcept {
    char buf[48];
    std::to_chars_result r{};
    if (!(x == x)) return add("nan");
    if (x > 1e300 * 1e10) return add("inf");
    if (x < -1e300 * 1e10) return add("-inf");
    if (x > -1e15 && x < 1e15)
      r = std::to_chars(buf, buf + sizeof(buf) - 1, x, std::chars_format::fixed, decimals);
    else
      r = std::to_chars(buf, buf + sizeof(buf) - 1, x, std::chars_format::scientific, decimals);
    if (r.ec != std::errc{}) return add("?");
    *r.ptr = '\0';
    return add(buf);
  }
  DetailText& add_int(long long v) noexcept {
    char buf[24];
    const std::to_chars_result r = std::to_chars(buf, buf + sizeof(buf) - 1, v);
    *r.ptr = '\0';
    return add(buf);
  }
  std::size_t size() const noexcept { return len_; }

 private:
  void terminate() noexcept {
    if (size_ > 0) out_[len_ < size_ ? len_ : size_ - 1] = '\0';
  }
  char* out_;
  std::size_t size_;
  std::size_t len_{0};
};

}  // namespace omav::flight
