#include "hal/can/can_log.hpp"

#include "hal/linux/fd_write.hpp"

namespace locopush::hal {

namespace {

constexpr char kHex[] = "0123456789ABCDEF";

// Appends characters to a fixed buffer; `ok` turns false once anything did not fit.
struct Line {
  char* p;
  std::size_t size;
  std::size_t len = 0;
  bool ok = true;

  void put(char c) {
    if (len + 1 < size) {
      p[len++] = c;
    } else {
      ok = false;
    }
  }
  void put(const char* s) {
    for (std::size_t i = 0; s[i] != '\0' && i < 64; ++i) put(s[i]);
  }
  void hex(std::uint32_t v, int digits) {
    for (int i = digits - 1; i >= 0; --i) put(kHex[(v >> (4 * i)) & 0xF]);
  }
  void decimal(std::uint64_t v, int min_digits) {
    char digits[20];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 && n < 20);
    for (int i = n; i < min_digits; ++i) put('0');
    while (n > 0) put(digits[--n]);
  }
};

}  // namespace

std::size_t format_candump_line(const CanLogRecord& r, const char* bus_name, TimeUs wall_offset_us,
                                char* out, std::size_t out_size) {
  Line line{out, out_size};
  const TimeUs t = r.stamp_us + wall_offset_us;
  const std::uint64_t us = t < 0 ? 0 : static_cast<std::uint64_t>(t);
  line.put('(');
  line.decimal(us / 1000000, 1);
  line.put('.');
  line.decimal(us % 1000000, 6);
  line.put(") ");
  line.put(bus_name);
  line.put(' ');
  const CanFrame& f = r.frame;
  // candump prints error frames with their class bits, extended ids with 8 digits.
  if (f.id & kCanErrFlag) {
    line.hex(f.id & (kCanErrFlag | kCanEffMask), 8);
  } else if (f.id & kCanEffFlag) {
    line.hex(f.id & kCanEffMask, 8);
  } else {
    line.hex(f.id & kCanSffMask, 3);
  }
  line.put('#');
  if (f.id & kCanRtrFlag) {
    line.put('R');
  } else {
    for (int i = 0; i < f.dlc && i < 8; ++i) line.hex(f.data[i], 2);
  }
  line.put('\n');
  if (!line.ok) return 0;
  out[line.len] = '\0';
  return line.len;
}

CanLog::CanLog(CanLogRecord* storage, std::uint32_t capacity)
    : storage_(storage),
      capacity_((capacity != 0 && (capacity & (capacity - 1)) == 0) ? capacity : 0),
      mask_(capacity_ - 1) {}

bool CanLog::record(TimeUs stamp_us, std::uint8_t bus, const CanFrame& frame) {
  const std::uint32_t head = head_.load(std::memory_order_relaxed);
  if (capacity_ == 0 || head - tail_.load(std::memory_order_acquire) >= capacity_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  CanLogRecord& r = storage_[head & mask_];
  r.stamp_us = stamp_us;
  r.bus = bus;
  r.frame = frame;
  head_.store(head + 1, std::memory_order_release);
  return true;
}

bool CanLog::pop(CanLogRecord& out) {
  const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
  if (tail == head_.load(std::memory_order_acquire)) return false;
  out = storage_[tail & mask_];
  tail_.store(tail + 1, std::memory_order_release);
  return true;
}

std::uint32_t CanLog::size() const {
  return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
}

int CanLog::drain(int fd, const char* const* bus_names, int n_buses, TimeUs wall_offset_us,
                  int max_records) {
  char chunk[4096];
  std::size_t used = 0;
  int drained = 0;
  auto flush = [&]() {
    const bool ok = write_all(fd, chunk, used);
    used = 0;
    return ok;
  };
  CanLogRecord r;
  while (drained < max_records && pop(r)) {
    const char* name = r.bus < n_buses ? bus_names[r.bus] : "can?";
    if (sizeof(chunk) - used < kCandumpLineMax && !flush()) return -1;
    used += format_candump_line(r, name, wall_offset_us, chunk + used, sizeof(chunk) - used);
    ++drained;
  }
  if (used > 0 && !flush()) return -1;
  return drained;
}

}  // namespace locopush::hal
