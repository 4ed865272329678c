#include "app/telemetry/log_writer.hpp"

#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include "app/telemetry/log_csv.hpp"

namespace omav::telemetry {

LogWriter::LogWriter(LogRing& ring, int n_units, int n_rotors, std::chrono::milliseconds wake) noexcept
    : ring_(ring), n_units_(n_units), n_rotors_(n_rotors), wake_(wake), acc_(n_units) {}

LogWriter::~LogWriter() { stop(); }

void LogWriter::fail(const char* what) {
  ++stats_.write_errors;
  if (stats_.error.empty()) stats_.error = std::string(what) + " " + path_ + ": " + std::strerror(errno);
  broken_ = true;
}

void LogWriter::start(const std::string& csv_path, const std::string& scratch_path) {
  path_ = csv_path;
  errno = 0;
  f_ = std::fopen(csv_path.c_str(), "w");
  if (f_ == nullptr) {
    fail("cannot create");
  } else {
    std::setvbuf(f_, csv_buf_, _IOFBF, kCsvBuf);
    write_log_csv_header(f_, n_units_, n_rotors_);
    if (std::ferror(f_)) fail("error writing");
  }
  if (!acc_.open(scratch_path, series_buf_, kSeriesBuf)) ++stats_.metrics_errors;
  // A small stack (the loop needs a few kB), SCHED_OTHER whatever the creator runs.
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, 256 * 1024);
  pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  pthread_attr_setschedpolicy(&attr, SCHED_OTHER);
  running_ = pthread_create(&thread_, &attr, &LogWriter::entry, this) == 0;
  pthread_attr_destroy(&attr);
  if (!running_) {
    ++stats_.write_errors;
    if (stats_.error.empty()) stats_.error = "cannot start the log writer thread";
  }
}

void* LogWriter::entry(void* self) noexcept {
  static_cast<LogWriter*>(self)->thread_main();
  return nullptr;
}

void LogWriter::thread_main() {
  // Not real-time: the default policy, whatever the creating thread had.
  sched_param sp{};
  int pol = -1;
  pthread_getschedparam(pthread_self(), &pol, &sp);
  policy_.store(pol);
  while (!stop_.load(std::memory_order_acquire)) {
    drain();
    std::this_thread::sleep_for(wake_);
  }
  drain();  // what the producer pushed before stop()
}

void LogWriter::drain() {
  bool wrote = false;
  while (ring_.pop(row_)) {
    acc_.add(row_);
    if (broken_) {
      ++stats_.rows_not_written;
      continue;
    }
    write_log_csv_row(f_, row_, n_units_, n_rotors_);
    ++stats_.rows_written;
    wrote = true;
  }
  // Errors surface when stdio hands the buffer to the kernel: check once per wake-up. The
  // rows since the last good flush may be partly lost: count them all as not written.
  if (wrote && !broken_ && (std::fflush(f_) != 0 || std::ferror(f_))) {
    stats_.rows_not_written += stats_.rows_written - flushed_rows_;
    stats_.rows_written = flushed_rows_;
    fail("error writing");
  }
  if (!broken_) flushed_rows_ = stats_.rows_written;
}

void LogWriter::stop() {
  if (stopped_) return;
  stopped_ = true;
  if (running_) {
    stop_.store(true, std::memory_order_release);
    pthread_join(thread_, nullptr);
    running_ = false;
  } else if (f_ != nullptr) {
    drain();  // no thread: at least what is there
  }
  if (f_ != nullptr) {
    errno = 0;
    if (std::fclose(f_) != 0 && !broken_) fail("error closing");
    f_ = nullptr;
  }
  stats_.metrics_errors += acc_.write_errors();
}

}  // namespace omav::telemetry
