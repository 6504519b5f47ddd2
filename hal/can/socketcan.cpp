#include "hal/can/socketcan.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>

namespace locopush::hal {

namespace {

constexpr int kBatch = 16;           // frames per sendmmsg / recvmmsg
constexpr int kMaxReceiveCalls = 4;  // per receive(): at most 64 records read

struct can_frame to_kernel(const CanFrame& f) {
  struct can_frame k;
  std::memset(&k, 0, sizeof(k));
  k.can_id = f.id;
  k.can_dlc = f.dlc > 8 ? 8 : f.dlc;
  std::memcpy(k.data, f.data, 8);
  return k;
}

bool from_kernel(const struct can_frame& k, CanFrame& f) {
  if (k.can_dlc > 8) return false;
  f.id = k.can_id;
  f.dlc = k.can_dlc;
  std::memcpy(f.data, k.data, 8);
  return true;
}

bool queue_full(int err) { return err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS; }

}  // namespace

int RawCanSocketOpener::open(int /*bus*/, const char* ifname, const CanIdFilter* filters,
                             int n_filters) {
  if (ifname == nullptr || std::strlen(ifname) >= IFNAMSIZ || n_filters < 0 ||
      n_filters > kMaxCanFilters) {
    errno = EINVAL;
    return -1;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return -1;

  struct can_filter kf[kMaxCanFilters];
  for (int i = 0; i < n_filters; ++i) {
    kf[i].can_id = filters[i].id;
    kf[i].can_mask = filters[i].mask;
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;  // every error class
  struct ifreq ifr;
  std::memset(&ifr, 0, sizeof(ifr));
  std::strncpy(ifr.ifr_name, ifname, IFNAMSIZ - 1);
  struct sockaddr_can addr;
  std::memset(&addr, 0, sizeof(addr));
  addr.can_family = AF_CAN;

  bool ok =
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf,
                   static_cast<socklen_t>(sizeof(kf[0]) * static_cast<unsigned>(n_filters))) == 0 &&
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) == 0 &&
      ::ioctl(fd, SIOCGIFINDEX, &ifr) == 0;
  if (ok) {
    addr.can_ifindex = ifr.ifr_ifindex;
    ok = ::bind(fd, reinterpret_cast<struct sockaddr*>(&addr), sizeof(addr)) == 0;
  }
  if (!ok) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    return -1;
  }
  return fd;
}

Status CanChannel::open(CanSocketOpener& opener, std::uint8_t bus, const char* ifname,
                        const CanIdFilter* filters, int n_filters, LinkStats* link, CanLog* log) {
  close();
  bus_ = bus;
  link_ = link;
  log_ = log;
  fd_ = opener.open(bus, ifname, filters, n_filters);
  if (fd_ < 0) {
    last_errno_ = errno;
    return Status::BadConfig;
  }
  // Whatever the opener did, this fd must never block the loop.
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK) < 0) {
    last_errno_ = errno;
    close();
    return Status::BadConfig;
  }
  return Status::Ok;
}

void CanChannel::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status CanChannel::send(const CanFrame* frames, int n, TimeUs now_us) {
  if (fd_ < 0) return Status::Closed;
  struct can_frame k[kBatch];
  struct iovec iov[kBatch];
  struct mmsghdr msgs[kBatch];
  int sent = 0;
  Status status = Status::Ok;
  // Each call sends at least one frame or ends the loop, so it runs at most n times.
  for (int calls = 0; sent < n && calls < n; ++calls) {
    const int count = (n - sent) < kBatch ? (n - sent) : kBatch;
    std::memset(msgs, 0, sizeof(msgs[0]) * static_cast<unsigned>(count));
    for (int i = 0; i < count; ++i) {
      k[i] = to_kernel(frames[sent + i]);
      iov[i].iov_base = &k[i];
      iov[i].iov_len = sizeof(k[i]);
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
    const int r = ::sendmmsg(fd_, msgs, static_cast<unsigned>(count), MSG_DONTWAIT);
    if (r > 0) {
      for (int i = 0; i < r && log_ != nullptr; ++i) log_->record(now_us, bus_, frames[sent + i]);
      sent += r;
      continue;
    }
    if (r < 0 && errno == EINTR) continue;
    last_errno_ = errno;
    if (r < 0 && queue_full(errno)) {
      ++stats_.send_would_block;
      status = Status::WouldBlock;
    } else {
      ++stats_.send_errors;
      if (link_ != nullptr) ++link_->device_errors;
      status = Status::DeviceError;
    }
    break;
  }
  stats_.frames_sent += static_cast<std::uint32_t>(sent);
  if (link_ != nullptr) {
    link_->frames_sent += static_cast<std::uint32_t>(sent);
    link_->frames_dropped += static_cast<std::uint32_t>(n - sent);
  }
  if (sent < n && status == Status::Ok) status = Status::WouldBlock;
  return status;
}

int CanChannel::receive(CanFrame* out, int max, TimeUs now_us) {
  if (fd_ < 0) return 0;
  struct can_frame k[kBatch];
  struct iovec iov[kBatch];
  struct mmsghdr msgs[kBatch];
  int count = 0;
  for (int calls = 0; calls < kMaxReceiveCalls && count < max; ++calls) {
    const int want = (max - count) < kBatch ? (max - count) : kBatch;
    std::memset(msgs, 0, sizeof(msgs[0]) * static_cast<unsigned>(want));
    for (int i = 0; i < want; ++i) {
      iov[i].iov_base = &k[i];
      iov[i].iov_len = sizeof(k[i]);
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
    const int r = ::recvmmsg(fd_, msgs, static_cast<unsigned>(want), MSG_DONTWAIT, nullptr);
    if (r < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        last_errno_ = errno;
        ++stats_.receive_errors;
      }
      break;
    }
    for (int i = 0; i < r; ++i) {
      CanFrame f;
      const bool whole = msgs[i].msg_len == sizeof(struct can_frame) &&
                         (msgs[i].msg_hdr.msg_flags & MSG_TRUNC) == 0;
      if (!whole || !from_kernel(k[i], f)) {
        ++stats_.bad_records;
        if (link_ != nullptr) ++link_->bad_frames;
        continue;
      }
      if (log_ != nullptr) log_->record(now_us, bus_, f);
      if (f.id & kCanErrFlag) {
        on_error_frame(f);
        continue;
      }
      ++stats_.frames_received;
      if (link_ != nullptr) ++link_->frames_received;
      out[count++] = f;
    }
    if (r < want) break;  // the queue is empty
  }
  return count;
}

void CanChannel::on_error_frame(const CanFrame& f) {
  CanErrorReport r;
  if (!decode_error_frame(f, r)) return;
  ++stats_.error_frames;
  if (link_ != nullptr) ++link_->device_errors;
  stats_.bus_off += r.bus_off ? 1u : 0u;
  stats_.error_passive += r.error_passive ? 1u : 0u;
  stats_.error_warning += r.error_warning ? 1u : 0u;
  stats_.restarts += r.restarted ? 1u : 0u;
  stats_.controller_overflows += r.controller_overflow ? 1u : 0u;
  stats_.protocol_errors += r.protocol_violation ? 1u : 0u;
  stats_.no_ack += r.no_ack ? 1u : 0u;
  stats_.tx_timeouts += r.tx_timeout ? 1u : 0u;
  stats_.state = next_bus_state(stats_.state, r);
}

}  // namespace locopush::hal
