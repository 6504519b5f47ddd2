// The log: a fixed ring of rows, one per tick, written on the control path (a copy, no I/O)
// and drained outside it (the simulator writes CSV from it). A full ring drops the newest row
// and counts it; the control path never waits for the drain.
#pragma once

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
  std::uint8_t stage1_status = 0, stage2_status = 0;  ///< mpc::QpStatus, 255 = not run
  std::uint8_t stage1_iterations = 0, stage2_iterations = 0;
  float stage1_us = 0.0f, stage2_us = 0.0f;  ///< solve times of this tick (0 when not run)
  float robot_p[3] = {}, robot_rpy[3] = {}, robot_v[3] = {};
  float box_x = 0, box_y = 0, box_yaw = 0, box_vx = 0, box_vy = 0, box_yaw_rate = 0;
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

  /// Copies a row in; false (and counted) when the ring is full.
  bool push(const LogRow& row) {
    if (head_ - tail_ >= static_cast<std::uint32_t>(Capacity)) {
      ++dropped_;
      return false;
    }
    rows_[head_ & (Capacity - 1)] = row;
    ++head_;
    return true;
  }
  /// Takes the oldest row out; false when empty.
  bool pop(LogRow& row) {
    if (tail_ == head_) return false;
    row = rows_[tail_ & (Capacity - 1)];
    ++tail_;
    return true;
  }
  std::uint32_t size() const { return head_ - tail_; }
  std::uint32_t dropped() const { return dropped_; }

 private:
  LogRow rows_[Capacity];
  std::uint32_t head_ = 0;
  std::uint32_t tail_ = 0;
  std::uint32_t dropped_ = 0;
};

}  // namespace locopush::loop
