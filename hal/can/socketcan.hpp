// SocketCAN plumbing shared by the motor bus and the IMU: how a bus's socket is made, and one
// open bus (a CanChannel) that sends and receives frames without ever blocking, decodes error
// frames into a bus state, counts everything and copies the traffic into an optional CanLog.
#pragma once

#include "hal/can/can_frame.hpp"
#include "hal/can/can_log.hpp"
#include "hal/interfaces.hpp"
#include "hal/status.hpp"

#include <cstdint>

namespace locopush::hal {

/// A receive filter: a frame passes when (frame.id & mask) == (id & mask).
struct CanIdFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

constexpr int kMaxCanFilters = 8;
/// Matches exactly one 11-bit data-frame id (not extended, not RTR).
constexpr CanIdFilter exact_standard_id(std::uint32_t id) {
  return {id & kCanSffMask, kCanSffMask | kCanEffFlag | kCanRtrFlag};
}

/// Makes the socket of one bus. The real one opens PF_CAN; tests hand out one end of a
/// socketpair(AF_UNIX, SOCK_SEQPACKET) that carries `struct can_frame` records.
class CanSocketOpener {
 public:
  virtual ~CanSocketOpener() = default;
  /// A non-blocking datagram fd for bus `bus` named `ifname` that delivers the frames passing
  /// `filters` plus error frames; -1 on failure (errno set). The caller owns the fd.
  virtual int open(int bus, const char* ifname, const CanIdFilter* filters, int n_filters) = 0;
};

/// PF_CAN / SOCK_RAW / CAN_RAW, non-blocking, bound to the interface, with the receive
/// filters and CAN_RAW_ERR_FILTER set to every error class.
class RawCanSocketOpener : public CanSocketOpener {
 public:
  int open(int bus, const char* ifname, const CanIdFilter* filters, int n_filters) override;
};

/// Counters and state of one bus. Monotonic.
struct CanBusStats {
  BusState state = BusState::Active;
  std::uint32_t frames_sent = 0;
  std::uint32_t frames_received = 0;   ///< data frames
  std::uint32_t send_would_block = 0;  ///< EAGAIN / ENOBUFS on send (frames dropped)
  std::uint32_t send_errors = 0;       ///< any other send failure (ENETDOWN, ...)
  std::uint32_t receive_errors = 0;    ///< a receive failure other than EAGAIN
  std::uint32_t bad_records = 0;       ///< datagrams that are no classic CAN frame
  std::uint32_t error_frames = 0;
  std::uint32_t bus_off = 0;
  std::uint32_t error_passive = 0;
  std::uint32_t error_warning = 0;
  std::uint32_t restarts = 0;
  std::uint32_t controller_overflows = 0;
  std::uint32_t protocol_errors = 0;
  std::uint32_t no_ack = 0;
  std::uint32_t tx_timeouts = 0;
};

/// One open bus.
class CanChannel {
 public:
  CanChannel() = default;
  ~CanChannel() { close(); }
  CanChannel(const CanChannel&) = delete;
  CanChannel& operator=(const CanChannel&) = delete;

  /// BadConfig if the opener fails (errno kept in last_errno()).
  Status open(CanSocketOpener& opener, std::uint8_t bus, const char* ifname,
              const CanIdFilter* filters, int n_filters, LinkStats* link, CanLog* log);
  void close();
  bool is_open() const { return fd_ >= 0; }

  /// Sends `n` frames in one call. Ok when all went out; WouldBlock when the queue filled
  /// (the rest are dropped and counted, never retried); DeviceError on any other failure.
  Status send(const CanFrame* frames, int n, TimeUs now_us);

  /// Reads what is waiting, up to `max` data frames, in a bounded number of calls. Error
  /// frames on the way update the state and counters and are not returned. Returns the
  /// number of data frames in `out`.
  int receive(CanFrame* out, int max, TimeUs now_us);

  BusState state() const { return stats_.state; }
  const CanBusStats& stats() const { return stats_; }
  int last_errno() const { return last_errno_; }

 private:
  void on_error_frame(const CanFrame& f);

  int fd_ = -1;
  std::uint8_t bus_ = 0;
  LinkStats* link_ = nullptr;
  CanLog* log_ = nullptr;
  CanBusStats stats_;
  int last_errno_ = 0;
};

}  // namespace locopush::hal
