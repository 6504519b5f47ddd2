// LogRing as a single-producer/single-consumer queue: a producer thread pushes, a consumer
// thread pops, at the same time.
#include "firmware/loop/log_ring.hpp"

#include <atomic>
#include <thread>
#include <vector>

#include "CppUTest/TestHarness.h"

using namespace locopush::loop;

namespace {

constexpr int kRows = 40000;

// A row whose every field follows from i, so a row copied while being written shows.
LogRow make_row(int i) {
  LogRow r;
  r.t_us = i;
  r.mode = static_cast<std::uint8_t>(i % 8);
  r.box_x = static_cast<float>(i);
  for (int k = 0; k < 12; ++k) {
    r.grf[k] = static_cast<float>(i + k);
    r.tau[k] = static_cast<float>(i - k);
  }
  return r;
}

bool row_is_whole(const LogRow& r) {
  const int i = static_cast<int>(r.t_us);
  if (r.mode != i % 8 || r.box_x != static_cast<float>(i)) return false;
  for (int k = 0; k < 12; ++k) {
    if (r.grf[k] != static_cast<float>(i + k) || r.tau[k] != static_cast<float>(i - k)) return false;
  }
  return true;
}

}  // namespace

TEST_GROUP(LogRingSpsc){};

TEST(LogRingSpsc, AConsumerThatKeepsUpGetsEveryRowOnceAndInOrder) {
  static LogRing<64> ring;  // small: the indices wrap the storage hundreds of times
  std::thread producer([] {
    for (int i = 0; i < kRows; ++i) {
      // Waits for room, so every push must succeed.
      while (ring.size() >= ring.capacity()) std::this_thread::yield();
      if (!ring.push(make_row(i))) return;
    }
  });
  int received = 0, out_of_order = 0, torn = 0;
  LogRow row;
  // Ends when every row has come, or (a lost row) when the producer has ended and the ring is empty.
  for (long spins = 0; received < kRows && spins < 400000000L; ++spins) {
    if (!ring.pop(row)) {
      std::this_thread::yield();
      continue;
    }
    if (row.t_us != received) ++out_of_order;
    if (!row_is_whole(row)) ++torn;
    ++received;
  }
  producer.join();
  LONGS_EQUAL(kRows, received);
  LONGS_EQUAL(0, out_of_order);
  LONGS_EQUAL(0, torn);
  LONGS_EQUAL(0, ring.dropped());
  LONGS_EQUAL(0, ring.size());
  CHECK_FALSE(ring.pop(row));
}

TEST(LogRingSpsc, ARingTheConsumerCannotKeepUpWithCountsEveryDropExactly) {
  static LogRing<32> ring;
  std::vector<char> accepted(kRows, 0);
  std::atomic<bool> refused_once{false}, done{false};
  std::thread producer([&] {
    for (int i = 0; i < kRows; ++i) {
      accepted[i] = ring.push(make_row(i)) ? 1 : 0;
      if (!accepted[i]) refused_once.store(true, std::memory_order_release);
    }
    done.store(true, std::memory_order_release);
  });
  // The consumer starts late (after the first refusal) and is slow, so rows are dropped.
  while (!refused_once.load(std::memory_order_acquire)) std::this_thread::yield();
  std::vector<int> got;
  got.reserve(kRows);
  int torn = 0;
  LogRow row;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    for (int k = 0; k < 8 && ring.pop(row); ++k) {
      got.push_back(static_cast<int>(row.t_us));
      if (!row_is_whole(row)) ++torn;
    }
    if (finished && ring.size() == 0) break;
    std::this_thread::yield();
  }
  producer.join();

  std::vector<int> want;
  for (int i = 0; i < kRows; ++i) {
    if (accepted[i]) want.push_back(i);
  }
  const int refused = kRows - static_cast<int>(want.size());
  CHECK(refused > 0);
  LONGS_EQUAL(refused, ring.dropped());
  LONGS_EQUAL(want.size(), got.size());
  CHECK(want == got);  // exactly the accepted rows, each once, in order
  LONGS_EQUAL(0, torn);
}
