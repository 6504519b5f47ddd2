#include "can_emulator.hpp"

#include <sys/socket.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>

namespace locopush::testing {

using namespace locopush::hal;

SocketpairOpener::SocketpairOpener(int buses)
    : near_(buses, -1), far_(buses, -1), fail_(buses, 0), handed_(buses, -1) {
  for (int b = 0; b < buses; ++b) {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, sv) == 0) {
      near_[b] = sv[0];
      far_[b] = sv[1];
    }
  }
}

SocketpairOpener::~SocketpairOpener() {
  for (int fd : near_) {
    if (fd >= 0) ::close(fd);
  }
  for (int fd : far_) {
    if (fd >= 0) ::close(fd);
  }
}

int SocketpairOpener::open(int bus, const char* ifname, const CanIdFilter* filters, int n_filters) {
  names.emplace_back(ifname);
  last_filters.assign(filters, filters + n_filters);
  if (bus < 0 || bus >= static_cast<int>(near_.size()) || fail_[bus] != 0) {
    errno = bus >= 0 && bus < static_cast<int>(fail_.size()) ? fail_[bus] : EINVAL;
    return -1;
  }
  const int fd = near_[bus];
  near_[bus] = -1;  // the backend owns it now
  handed_[bus] = fd;
  return fd;
}

bool write_can_frame(int fd, const can_frame& f) {
  return ::send(fd, &f, sizeof(f), MSG_DONTWAIT) == static_cast<ssize_t>(sizeof(f));
}

can_frame make_can_frame(canid_t id, std::initializer_list<unsigned> bytes) {
  can_frame f;
  std::memset(&f, 0, sizeof(f));
  f.can_id = id;
  for (unsigned b : bytes) f.data[f.can_dlc++] = static_cast<__u8>(b);
  return f;
}

can_frame to_can_frame(const CanFrame& in) {
  can_frame f;
  std::memset(&f, 0, sizeof(f));
  f.can_id = in.id;
  f.can_dlc = in.dlc;
  std::memcpy(f.data, in.data, 8);
  return f;
}

std::vector<can_frame> read_can_frames(int fd) {
  // Batches of recvmmsg: one system call for what a tick brings (UML guests pay dearly per call).
  constexpr int kBatch = 64;
  std::vector<can_frame> out;
  for (;;) {
    can_frame k[kBatch];
    iovec iov[kBatch];
    mmsghdr msgs[kBatch] = {};
    for (int i = 0; i < kBatch; ++i) {
      iov[i] = {&k[i], sizeof(k[i])};
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
    const int n = ::recvmmsg(fd, msgs, kBatch, MSG_DONTWAIT, nullptr);
    for (int i = 0; i < n; ++i) {
      if (msgs[i].msg_len == sizeof(can_frame)) out.push_back(k[i]);
    }
    if (n < kBatch) break;
  }
  return out;
}

int write_can_frames(int fd, const std::vector<can_frame>& frames) {
  std::vector<iovec> iov(frames.size());
  std::vector<mmsghdr> msgs(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    iov[i] = {const_cast<can_frame*>(&frames[i]), sizeof(can_frame)};
    msgs[i] = {};
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
  }
  if (frames.empty()) return 0;
  const int n = ::sendmmsg(fd, msgs.data(), static_cast<unsigned>(msgs.size()), MSG_DONTWAIT);
  return n < 0 ? 0 : n;
}

MotorEmulator::MotorEmulator(const std::array<int, kNumLegs>& fds, const MotorRanges& ranges,
                             std::uint32_t master_id, std::array<std::uint8_t, 3> motor_ids)
    : fds_(fds), ranges_(ranges), master_id_(master_id), ids_(motor_ids) {}

int MotorEmulator::serve() {
  int seen = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    std::vector<can_frame> replies;
    for (const can_frame& k : read_can_frames(fds_[leg])) {
      ++seen;
      CanFrame f;
      f.id = k.can_id;
      f.dlc = k.can_dlc;
      std::memcpy(f.data, k.data, 8);
      int axis = -1;
      for (int a = 0; a < 3; ++a) {
        if (is_standard_data_frame(f) && f.id == ids_[a]) axis = a;
      }
      if (axis < 0) {
        ++foreign_frames;
        continue;
      }
      Motor& m = motor[leg * 3 + axis];
      MotorControl what;
      if (decode_control(f, what)) {
        ++m.control_frames;
        if (what == MotorControl::EnterMotorMode) m.motor_mode = true;
        if (what == MotorControl::ExitMotorMode) m.motor_mode = false;
        if (what == MotorControl::ZeroPosition) ++m.zeroed;
      } else if (decode_command(f, ranges_, m.last) == Status::Ok) {
        ++m.commands;
      } else {
        ++foreign_frames;
        continue;
      }
      answer(leg, axis, replies);
    }
    replies_sent += write_can_frames(fds_[leg], replies);
  }
  return seen;
}

void MotorEmulator::answer(int leg, int axis, std::vector<can_frame>& replies) {
  const int joint = leg * 3 + axis;
  if (drop_[joint] != 0) {
    if (drop_[joint] > 0) --drop_[joint];
    return;
  }
  const Motor& m = motor[joint];
  MotorReply r;
  r.motor_id = ids_[axis];
  r.q = m.last.q;
  r.dq = m.last.dq;
  r.tau = m.last.tau_ff;
  CanFrame f;
  encode_reply(r, master_id_, ranges_, f);
  if (hold_[joint]) {
    held_.emplace_back(leg, to_can_frame(f));
  } else {
    replies.push_back(to_can_frame(f));
  }
}

int MotorEmulator::release_held() {
  int n = 0;
  for (const auto& [leg, f] : held_) n += write_can_frame(fds_[leg], f) ? 1 : 0;
  replies_sent += n;
  held_.clear();
  return n;
}

}  // namespace locopush::testing
