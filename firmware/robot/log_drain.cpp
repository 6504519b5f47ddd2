#include "firmware/robot/log_drain.hpp"

#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>

#include "firmware/robot/log_csv.hpp"
#include "hal/linux/fd_write.hpp"

namespace locopush::robot {

namespace {

std::int64_t now_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// The CPUs the drain may use: `cpu` alone, or every CPU this process may use but `avoid`
// (all of them if `avoid` is the only one). Returns how many are in the set.
int drain_cpus(int cpu, int avoid, cpu_set_t& set) {
  CPU_ZERO(&set);
  if (cpu >= 0) {
    if (cpu >= CPU_SETSIZE) return 0;
    CPU_SET(cpu, &set);
    return 1;
  }
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof(allowed), &allowed) != 0) return 0;
  int n = 0;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &allowed) && c != avoid) {
      CPU_SET(c, &set);
      ++n;
    }
  }
  return n;
}

}  // namespace

const char* to_string(DrainStatus s) {
  switch (s) {
    case DrainStatus::Ok: return "ok";
    case DrainStatus::NothingToDrain: return "nothing-to-drain";
    case DrainStatus::BadConfig: return "bad-config";
    case DrainStatus::WriteFailed: return "write-failed";
    case DrainStatus::ThreadFailed: return "thread-failed";
  }
  return "unknown";
}

DrainStatus LogDrain::start(const LogDrainConfig& config) {
  if (running_ || config.period_ms < 1 || config.period_ms > 1000) return DrainStatus::BadConfig;
  const bool rows = config.csv_fd >= 0 && pop_ != nullptr;
  const bool can = config.can_fd >= 0 && config.can_log != nullptr;
  if (!rows && !can) return DrainStatus::NothingToDrain;
  config_ = config;
  stats_ = LogDrainStats{};
  stop_.store(false, std::memory_order_relaxed);
  start_ns_ = now_ns(CLOCK_MONOTONIC);

  if (rows) {
    char header[kLogCsvLineMax];
    const std::size_t n = format_log_csv_header(header, sizeof(header));
    if (n == 0 || !hal::write_all(config_.csv_fd, header, n)) return DrainStatus::WriteFailed;
    stats_.bytes += n;
  }

  // The stack: ours, every page touched now (and locked with the rest of .bss by mlockall).
  for (std::size_t i = 0; i < kStackBytes; i += 4096) static_cast<volatile unsigned char*>(stack_)[i] = 0;

  pthread_attr_t attr;
  if (pthread_attr_init(&attr) != 0) return DrainStatus::ThreadFailed;
  int err = pthread_attr_setstack(&attr, stack_, kStackBytes);
  // Its own scheduling, not the creator's (which may already be the loop's SCHED_FIFO).
  if (err == 0) err = pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  sched_param sp{};
  const bool fifo = config_.priority > 0;
  sp.sched_priority = fifo ? config_.priority : 0;
  if (err == 0) err = pthread_attr_setschedpolicy(&attr, fifo ? SCHED_FIFO : SCHED_OTHER);
  if (err == 0) err = pthread_attr_setschedparam(&attr, &sp);
  cpu_set_t cpus;
  const int n_cpus = drain_cpus(config_.cpu, config_.avoid_cpu, cpus);
  if (err == 0 && n_cpus > 0) err = pthread_attr_setaffinity_np(&attr, sizeof(cpus), &cpus);
  stats_.pinned_cpus = n_cpus;
  if (err == 0) err = pthread_create(&thread_, &attr, &LogDrain::thread_main, this);
  if (err == EPERM && fifo) {
    // No right to SCHED_FIFO: the drain runs at normal priority, which is below the loop's anyway.
    sp.sched_priority = 0;
    pthread_attr_setschedpolicy(&attr, SCHED_OTHER);
    pthread_attr_setschedparam(&attr, &sp);
    err = pthread_create(&thread_, &attr, &LogDrain::thread_main, this);
    stats_.fifo = false;
  } else {
    stats_.fifo = fifo;
  }
  pthread_attr_destroy(&attr);
  if (err != 0) {
    start_errno_ = err;
    return DrainStatus::ThreadFailed;
  }
  running_ = true;
  return DrainStatus::Ok;
}

void LogDrain::stop() {
  if (!running_) return;
  stop_.store(true, std::memory_order_release);
  pthread_join(thread_, nullptr);
  running_ = false;
}

void* LogDrain::thread_main(void* self) {
  static_cast<LogDrain*>(self)->run();
  return nullptr;
}

void LogDrain::run() {
  const std::int64_t period_ns = static_cast<std::int64_t>(config_.period_ms) * 1000000;
  std::int64_t next = now_ns(CLOCK_MONOTONIC);
  // One pass per period until stop() is seen; the pass after seeing it empties what the loop
  // pushed before it returned (the loop has ended when stop() is called).
  for (;;) {
    const bool stopping = stop_.load(std::memory_order_acquire);
    pass();
    if (stopping) break;
    next += period_ns;
    const std::int64_t now = now_ns(CLOCK_MONOTONIC);
    if (next < now) next = now;  // a pass that took longer than a period: no catching up
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(next / 1000000000);
    ts.tv_nsec = static_cast<long>(next % 1000000000);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
  if (config_.csv_fd >= 0) fdatasync(config_.csv_fd);
  if (config_.can_fd >= 0) fdatasync(config_.can_fd);
  stats_.thread_cpu_ns = now_ns(CLOCK_THREAD_CPUTIME_ID);
  stats_.wall_ns = now_ns(CLOCK_MONOTONIC) - start_ns_;
}

std::uint64_t LogDrain::pass() {
  ++stats_.passes;
  std::uint64_t n = 0;
  // Bounded: each round takes at most kMaxPerPass of each; a ring of up to 2^16 entries is
  // empty after one round unless the producer outruns the drain.
  for (int round = 0; round < 4; ++round) {
    const std::uint64_t rows = drain_rows();
    const std::uint64_t records = drain_can();
    n += rows + records;
    if (rows < kMaxPerPass && records < kMaxPerPass) break;
  }
  return n;
}

bool LogDrain::write_buffer(std::uint32_t rows) {
  const bool ok = used_ == 0 || hal::write_all(config_.csv_fd, buffer_, used_);
  if (ok) {
    stats_.bytes += used_;
    stats_.rows += rows;
  } else {
    ++stats_.write_errors;
    stats_.rows_lost += rows;
  }
  used_ = 0;
  return ok;
}

std::uint64_t LogDrain::drain_rows() {
  if (config_.csv_fd < 0 || pop_ == nullptr) return 0;
  loop::LogRow row;
  std::uint32_t n = 0, pending = 0;
  used_ = 0;
  while (n < kMaxPerPass && pop_(ring_, row)) {
    if (kBufferBytes - used_ < kLogCsvLineMax) {
      write_buffer(pending);
      pending = 0;
    }
    used_ += format_log_csv_row(row, buffer_ + used_, kBufferBytes - used_);
    ++n;
    ++pending;
  }
  write_buffer(pending);
  if (n > stats_.max_pass_rows) stats_.max_pass_rows = n;
  return n;
}

std::uint64_t LogDrain::drain_can() {
  if (config_.can_fd < 0 || config_.can_log == nullptr) return 0;
  const int n = config_.can_log->drain(config_.can_fd, config_.can_bus_names, config_.can_buses,
                                       config_.can_wall_offset_us, static_cast<int>(kMaxPerPass));
  if (n < 0) {
    // drain() stops at a failed write; the lines of that chunk are lost.
    ++stats_.write_errors;
    return 0;
  }
  stats_.can_records += static_cast<std::uint64_t>(n);
  return static_cast<std::uint64_t>(n);
}

}  // namespace locopush::robot
