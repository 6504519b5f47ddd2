// The log: a fixed ring of rows, one per tick, written on the control path (a copy, no I/O)
// and drained outside it (the simulator pops it on its own thread after each tick; the robot
// program and the dry run pop it on a drain thread, firmware/robot/log_drain.hpp). A full ring
// drops the newest row and counts it; the control path never waits for the drain.
//
// Single producer, single consumer: push() from one thread, pop() from one (possibly other)
// thread. The producer owns head_, the consumer tail_; each publishes its index with a release
// store and reads the other's with an acquire load, so a row is completely copied in before
// the consumer can see it and completely copied out before the producer may overwrite it.
// The indices run freely and wrap at 2^32; with a power-of-two capacity head - tail is the
// fill level throughout.
#pragma once

#include <atomic>
#include <cstdint>

namespace locopush::loop {

/// One tick of the signals a user plots. Units: m, rad, m/s, rad/s, N, us.
struct LogRow {
  std::int64_t t_us = 0;
  std::uint8_t mode = 0;
  std::uint8_t fault = 0;         ///< last fault (valid when has_fault)
  std::uint8_t has_fault = 0;
  std::uint8_t contacts = 0;      ///< bit i: leg i in stance (FR, FL, RR, RL)
  std::uint8_t head_on_face = 0;
  std::uint8_t face = 0;          ///< the box's face being pushed (0 rear, 1 right, 2 front, 3 left)
  std::uint8_t stage1_status = 0, stage2_status = 0;  ///< mpc::QpStatus, 255 = not run
  std::uint8_t stage1_iterations = 0, stage2_iterations = 0;
  /// The solvers run after the log row: stage 1's status and time appear in the tick after it
  /// ran, stage 2's (its slices summed over the period) in the tick its plan is first used.
  float stage1_us = 0.0f, stage2_us = 0.0f;
  float est_box_mass = 0.0f, est_box_mu = 0.0f;  ///< the box-parameter estimate [kg], []
  float est_box_confidence = 0.0f;                ///< its confidence, 0 (the prior) .. 1
  float push_force[2] = {};  ///< the force on the box from the trunk's balance [N, world] (its input)
  float plan_age_ms = -1.0f;  ///< age of the plan the legs follow: now - when its state was measured (-1: none)
  float robot_p[3] = {}, robot_rpy[3] = {}, robot_v[3] = {};
  float box_x = 0, box_y = 0, box_yaw = 0, box_vx = 0, box_vy = 0, box_yaw_rate = 0;
  float box_tilt = 0;         ///< the box's lean from its mocap attitude [rad] (BoxEstimate::tilt_rad)
  float ref_x = 0, ref_y = 0, ref_yaw = 0, ref_speed = 0;  ///< box reference now
  float robot_ref_p[3] = {};  ///< stage 2's trunk reference now
  float f_c = 0, d = 0;       ///< the push the current plan applies now
  float grf[12] = {};         ///< commanded ground reaction forces, world
  float tau[12] = {};         ///< feed-forward joint torques sent
};

template <int Capacity>
class LogRing {
 public:
  static_assert(Capacity > 0 && (Capacity & (Capacity - 1)) == 0, "capacity must be a power of two");

  static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "the ring needs lock-free indices");

  static constexpr std::uint32_t capacity() { return static_cast<std::uint32_t>(Capacity); }

  /// Producer: copies a row in; false (and counted) when the ring is full.
  bool push(const LogRow& row) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= capacity()) {
      dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return false;
    }
    rows_[head & (capacity() - 1)] = row;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  /// Consumer: takes the oldest row out; false when empty.
  bool pop(LogRow& row) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    row = rows_[tail & (capacity() - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  /// Rows waiting; exact on either thread's side when the other is idle, a snapshot otherwise.
  std::uint32_t size() const {
    const std::uint32_t tail = tail_.load(std::memory_order_acquire);
    return head_.load(std::memory_order_acquire) - tail;
  }
  /// Rows refused because the ring was full (written by the producer only).
  std::uint32_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  LogRow rows_[Capacity];
  std::atomic<std::uint32_t> head_{0};  ///< next slot to fill; written by the producer
  std::atomic<std::uint32_t> tail_{0};  ///< next slot to empty; written by the consumer
  std::atomic<std::uint32_t> dropped_{0};
};

}  // namespace locopush::loop
