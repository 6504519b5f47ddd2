#include "firmware/robot/robot_config.hpp"

#include <cstring>

#include "firmware/control/path_csv.hpp"
#include "firmware/control/push_limits.hpp"

namespace locopush::robot {

namespace {

enum class Kind : std::uint8_t { IfName, FilePath, Int, Real, Word };

enum class Key : std::uint8_t {
  CanFr, CanFl, CanRr, CanRl, CanImu,
  MocapDevice, MocapBaud, MocapRobotId, MocapBoxId,
  PathFile, BoxMass, BoxDepth, BoxWidth, BoxMu, BoxHeight, Controller, BoxEstimation,
  Cpu, Priority, Realtime, Duration, LateThreshold, PrefaultStack, StopHold, AllocGuard,
  LogCsv, CanLog, LogPeriod, LogPriority, LogCpu,
};

struct KeySpec {
  Key key;
  const char* name;
  Kind kind;
  double min, max;  ///< for Int and Real
  bool required;
};

constexpr KeySpec kKeys[] = {
    {Key::CanFr, "can_fr", Kind::IfName, 0, 0, false},
    {Key::CanFl, "can_fl", Kind::IfName, 0, 0, false},
    {Key::CanRr, "can_rr", Kind::IfName, 0, 0, false},
    {Key::CanRl, "can_rl", Kind::IfName, 0, 0, false},
    {Key::CanImu, "can_imu", Kind::IfName, 0, 0, false},
    {Key::MocapDevice, "mocap_device", Kind::FilePath, 0, 0, false},
    {Key::MocapBaud, "mocap_baud", Kind::Int, 1, 4000000, false},
    {Key::MocapRobotId, "mocap_robot_id", Kind::Int, 0, 255, false},
    {Key::MocapBoxId, "mocap_box_id", Kind::Int, 0, 255, false},
    {Key::PathFile, "path_file", Kind::FilePath, 0, 0, true},
    {Key::BoxMass, "box_mass_kg", Kind::Real, 0.01, 1000.0, false},
    {Key::BoxDepth, "box_depth_m", Kind::Real, 0.01, 5.0, false},
    {Key::BoxWidth, "box_width_m", Kind::Real, 0.01, 5.0, false},
    {Key::BoxMu, "box_mu", Kind::Real, 0.0, 2.0, false},
    {Key::BoxHeight, "box_height_m", Kind::Real, 0.01, 5.0, false},
    {Key::Controller, "controller", Kind::Word, 0, 0, false},
    {Key::BoxEstimation, "box_estimation", Kind::Word, 0, 0, false},
    {Key::Cpu, "cpu", Kind::Int, -1, 1023, false},
    {Key::Priority, "priority", Kind::Int, 0, 99, false},
    {Key::Realtime, "realtime", Kind::Word, 0, 0, false},
    {Key::Duration, "duration_s", Kind::Real, 0.0, 1.0e6, false},
    {Key::LateThreshold, "late_threshold_us", Kind::Int, 1, 1000000, false},
    {Key::PrefaultStack, "prefault_stack_kib", Kind::Int, 0, 1024, false},
    {Key::StopHold, "stop_hold_ms", Kind::Int, 0, 10000, false},
    {Key::AllocGuard, "alloc_guard", Kind::Word, 0, 0, false},
    {Key::LogCsv, "log_csv", Kind::FilePath, 0, 0, false},
    {Key::CanLog, "can_log", Kind::FilePath, 0, 0, false},
    {Key::LogPeriod, "log_period_ms", Kind::Int, 1, 1000, false},
    {Key::LogPriority, "log_priority", Kind::Int, 0, 98, false},
    {Key::LogCpu, "log_cpu", Kind::Int, -1, 1023, false},
};
constexpr int kKeyCount = static_cast<int>(sizeof(kKeys) / sizeof(kKeys[0]));

constexpr bool table_in_key_order() {
  for (int i = 0; i < kKeyCount; ++i) {
    if (static_cast<int>(kKeys[i].key) != i) return false;
  }
  return true;
}
static_assert(table_in_key_order(), "kKeys rows must be in Key order");

/// The baud rates SerialMocap accepts (hal/mocap/serial_mocap.cpp).
constexpr int kBauds[] = {9600,   19200,  38400,   57600,   115200,  230400,  460800,
                          500000, 921600, 1000000, 1500000, 2000000, 3000000, 4000000};

struct Text {
  const char* begin;
  const char* end;
  std::size_t size() const { return static_cast<std::size_t>(end - begin); }
  bool equals(const char* s) const {
    const std::size_t n = std::strlen(s);
    return n == size() && std::memcmp(begin, s, n) == 0;
  }
};

bool is_blank(char c) { return c == ' ' || c == '\t'; }

Text trim(Text t) {
  while (t.begin < t.end && is_blank(*t.begin)) ++t.begin;
  while (t.end > t.begin && is_blank(t.end[-1])) --t.end;
  return t;
}

void copy_key(Text t, char (&out)[RobotConfigResult::kKeyLen]) {
  std::size_t n = t.size();
  if (n >= sizeof(out)) n = sizeof(out) - 1;
  std::memcpy(out, t.begin, n);
  out[n] = '\0';
}

RobotConfigResult error(RobotConfigStatus s, int line, const char* message, Text key) {
  RobotConfigResult r;
  r.status = s;
  r.line = line;
  r.message = message;
  copy_key(key, r.key);
  return r;
}

bool parse_int(Text t, long& out) {
  const char* p = t.begin;
  bool negative = false;
  if (p < t.end && (*p == '-' || *p == '+')) negative = *p++ == '-';
  if (p == t.end) return false;
  long v = 0;
  for (; p < t.end; ++p) {
    if (*p < '0' || *p > '9') return false;
    if (v > 100000000L) return false;  // far beyond every key's range
    v = 10 * v + (*p - '0');
  }
  out = negative ? -v : v;
  return true;
}

template <std::size_t N>
bool copy_text(Text t, char (&out)[N]) {
  if (t.size() >= N) return false;
  std::memcpy(out, t.begin, t.size());
  out[t.size()] = '\0';
  return true;
}

// A value for one key, already trimmed and non-empty. Ok or the error's status and message.
RobotConfigStatus apply(const KeySpec& spec, Text v, RobotConfig& c, const char*& message) {
  long n = 0;
  double x = 0.0;
  switch (spec.kind) {
    case Kind::IfName:
      for (const char* p = v.begin; p < v.end; ++p) {
        if (*p == '/' || is_blank(*p)) {
          message = "an interface name has no '/' or spaces";
          return RobotConfigStatus::BadChoice;
        }
      }
      message = "an interface name has at most 15 characters";
      break;
    case Kind::FilePath:
      message = "a path has at most 255 characters";
      break;
    case Kind::Int:
      if (!parse_int(v, n)) {
        message = "expected a whole number";
        return RobotConfigStatus::BadNumber;
      }
      if (n < spec.min || n > spec.max) {
        message = "number out of range for this key";
        return RobotConfigStatus::OutOfRange;
      }
      break;
    case Kind::Real:
      if (!control::parse_decimal(v.begin, v.end, x)) {
        message = "expected a decimal number";
        return RobotConfigStatus::BadNumber;
      }
      if (!(x >= spec.min && x <= spec.max)) {
        message = "number out of range for this key";
        return RobotConfigStatus::OutOfRange;
      }
      break;
    case Kind::Word:
      break;
  }

  bool fits = true;
  switch (spec.key) {
    case Key::CanFr: fits = copy_text(v, c.can_leg[0]); break;
    case Key::CanFl: fits = copy_text(v, c.can_leg[1]); break;
    case Key::CanRr: fits = copy_text(v, c.can_leg[2]); break;
    case Key::CanRl: fits = copy_text(v, c.can_leg[3]); break;
    case Key::CanImu: fits = copy_text(v, c.can_imu); break;
    case Key::MocapDevice: fits = copy_text(v, c.mocap_device); break;
    case Key::PathFile: fits = copy_text(v, c.path_file); break;
    case Key::LogCsv: fits = copy_text(v, c.log_csv); break;
    case Key::CanLog: fits = copy_text(v, c.can_log); break;
    case Key::LogPeriod: c.log_period_ms = static_cast<std::uint32_t>(n); break;
    case Key::LogPriority: c.log_priority = static_cast<int>(n); break;
    case Key::LogCpu: c.log_cpu = static_cast<int>(n); break;
    case Key::MocapBaud: {
      bool known = false;
      for (int b : kBauds) known = known || b == n;
      if (!known) {
        message = "a baud rate termios knows (e.g. 115200, 921600, 1000000)";
        return RobotConfigStatus::BadChoice;
      }
      c.mocap_baud = static_cast<int>(n);
      break;
    }
    case Key::MocapRobotId: c.mocap_robot_id = static_cast<std::uint8_t>(n); break;
    case Key::MocapBoxId: c.mocap_box_id = static_cast<std::uint8_t>(n); break;
    case Key::BoxMass: c.box_mass_kg = x; break;
    case Key::BoxDepth: c.box_depth_m = x; break;
    case Key::BoxWidth: c.box_width_m = x; break;
    case Key::BoxMu: c.box_mu = x; break;
    case Key::BoxHeight: c.box_height_m = x; break;
    case Key::Cpu: c.cpu = static_cast<int>(n); break;
    case Key::Priority: c.priority = static_cast<int>(n); break;
    case Key::Duration: c.duration_s = x; break;
    case Key::LateThreshold: c.late_threshold_us = static_cast<std::uint32_t>(n); break;
    case Key::PrefaultStack: c.prefault_stack_kib = static_cast<std::uint32_t>(n); break;
    case Key::StopHold: c.stop_hold_ms = static_cast<std::uint32_t>(n); break;
    case Key::Controller:
      if (v.equals("fixed")) {
        c.controller = loop::ControllerKind::FixedContact;
      } else if (v.equals("heuristic")) {
        c.controller = loop::ControllerKind::Heuristic;
      } else if (v.equals("hmpc")) {
        c.controller = loop::ControllerKind::Hmpc;
      } else {
        message = "expected fixed, heuristic or hmpc";
        return RobotConfigStatus::BadChoice;
      }
      break;
    case Key::BoxEstimation:
      if (v.equals("on") || v.equals("off")) {
        c.box_estimation = v.equals("on");
      } else {
        message = "expected on or off";
        return RobotConfigStatus::BadChoice;
      }
      break;
    case Key::Realtime:
      if (v.equals("strict")) {
        c.realtime = RealtimeMode::Strict;
      } else if (v.equals("best_effort")) {
        c.realtime = RealtimeMode::BestEffort;
      } else {
        message = "expected strict or best_effort";
        return RobotConfigStatus::BadChoice;
      }
      break;
    case Key::AllocGuard:
      if (v.equals("count")) {
        c.alloc_guard = AllocGuardMode::Count;
      } else if (v.equals("abort")) {
        c.alloc_guard = AllocGuardMode::Abort;
      } else {
        message = "expected count or abort";
        return RobotConfigStatus::BadChoice;
      }
      break;
  }
  return fits ? RobotConfigStatus::Ok : RobotConfigStatus::ValueTooLong;
}

}  // namespace

const char* to_string(RealtimeMode m) {
  switch (m) {
    case RealtimeMode::Strict: return "strict";
    case RealtimeMode::BestEffort: return "best_effort";
  }
  return "unknown";
}

const char* to_string(RobotConfigStatus s) {
  switch (s) {
    case RobotConfigStatus::Ok: return "ok";
    case RobotConfigStatus::LineTooLong: return "line-too-long";
    case RobotConfigStatus::BadCharacter: return "bad-character";
    case RobotConfigStatus::MissingEquals: return "missing-equals";
    case RobotConfigStatus::EmptyKey: return "empty-key";
    case RobotConfigStatus::EmptyValue: return "empty-value";
    case RobotConfigStatus::UnknownKey: return "unknown-key";
    case RobotConfigStatus::DuplicateKey: return "duplicate-key";
    case RobotConfigStatus::BadNumber: return "bad-number";
    case RobotConfigStatus::OutOfRange: return "out-of-range";
    case RobotConfigStatus::BadChoice: return "bad-choice";
    case RobotConfigStatus::ValueTooLong: return "value-too-long";
    case RobotConfigStatus::MissingKey: return "missing-key";
    case RobotConfigStatus::Unpushable: return "unpushable";
  }
  return "unknown";
}

RobotConfigResult parse_robot_config(const char* text, std::size_t length, RobotConfig& out) {
  int seen_line[kKeyCount] = {};
  const char* const end = text + length;
  const char* p = text;
  int line = 0;
  // Every byte is visited once: the loop ends after at most `length` + 1 lines.
  while (p < end) {
    ++line;
    const char* eol = p;
    while (eol < end && *eol != '\n') ++eol;
    Text raw{p, eol};
    p = eol < end ? eol + 1 : end;
    if (raw.end > raw.begin && raw.end[-1] == '\r') --raw.end;
    if (raw.size() > static_cast<std::size_t>(kMaxLineLength)) {
      return error(RobotConfigStatus::LineTooLong, line, "lines have at most 255 characters", {raw.begin, raw.begin});
    }
    for (const char* q = raw.begin; q < raw.end; ++q) {
      const unsigned char ch = static_cast<unsigned char>(*q);
      if ((ch < 0x20 && ch != '\t') || ch == 0x7f) {
        return error(RobotConfigStatus::BadCharacter, line, "control character in the line", {raw.begin, raw.begin});
      }
    }
    // "#" starts a comment wherever it is.
    const char* hash = raw.begin;
    while (hash < raw.end && *hash != '#') ++hash;
    const Text content = trim({raw.begin, hash});
    if (content.size() == 0) continue;

    const char* eq = content.begin;
    while (eq < content.end && *eq != '=') ++eq;
    if (eq == content.end) {
      return error(RobotConfigStatus::MissingEquals, line, "expected key = value", {content.begin, content.begin});
    }
    const Text key = trim({content.begin, eq});
    const Text value = trim({eq + 1, content.end});
    if (key.size() == 0) return error(RobotConfigStatus::EmptyKey, line, "no key before '='", key);

    int index = -1;
    for (int i = 0; i < kKeyCount; ++i) {
      if (key.equals(kKeys[i].name)) index = i;
    }
    if (index < 0) return error(RobotConfigStatus::UnknownKey, line, "unknown key", key);
    if (seen_line[index] != 0) return error(RobotConfigStatus::DuplicateKey, line, "key given twice", key);
    seen_line[index] = line;
    if (value.size() == 0) return error(RobotConfigStatus::EmptyValue, line, "no value after '='", key);

    const char* message = "ok";
    const RobotConfigStatus s = apply(kKeys[index], value, out, message);
    if (s != RobotConfigStatus::Ok) return error(s, line, message, key);
  }

  for (int i = 0; i < kKeyCount; ++i) {
    if (kKeys[i].required && seen_line[i] == 0) {
      const char* name = kKeys[i].name;
      return error(RobotConfigStatus::MissingKey, 0, "required key missing", {name, name + std::strlen(name)});
    }
  }
  if (out.mocap_robot_id == out.mocap_box_id) {
    const int robot_line = seen_line[static_cast<int>(Key::MocapRobotId)];
    const int box_line = seen_line[static_cast<int>(Key::MocapBoxId)];
    const bool box_last = box_line >= robot_line;
    const char* name = box_last ? "mocap_box_id" : "mocap_robot_id";
    return error(RobotConfigStatus::BadChoice, box_last ? box_line : robot_line,
                 "robot and box need different mocap component ids", {name, name + std::strlen(name)});
  }
  // The drain must never compete with the loop: SCHED_FIFO only below the loop's priority.
  if (out.log_priority > 0 && (out.priority == 0 || out.log_priority >= out.priority)) {
    const char* name = "log_priority";
    return error(RobotConfigStatus::OutOfRange, seen_line[static_cast<int>(Key::LogPriority)],
                 "log_priority must be below priority (and 0 when priority is 0)", {name, name + std::strlen(name)});
  }
  // A box the A1 cannot push is refused here, on the line of the key it is about.
  const control::PushCheckResult push = control::check_pushable(firmware_config(out).box, push_limits(firmware_config(out)));
  if (!push.ok()) {
    Key key = Key::BoxWidth;
    switch (push.status) {
      case control::PushCheck::TooDeepToSteer: key = Key::BoxDepth; break;
      case control::PushCheck::TooHeavyForPush:
      case control::PushCheck::TooHeavyForFeet: key = Key::BoxMass; break;
      case control::PushCheck::TooLow:
      case control::PushCheck::TooTall: key = Key::BoxHeight; break;
      case control::PushCheck::TipsUnderPush: key = Key::BoxMu; break;
      default: break;
    }
    const char* name = kKeys[static_cast<int>(key)].name;
    RobotConfigResult r = error(RobotConfigStatus::Unpushable, seen_line[static_cast<int>(key)], push.reason,
                                {name, name + std::strlen(name)});
    r.value = push.value;
    r.limit = push.limit;
    r.unit = push.unit;
    return r;
  }
  return RobotConfigResult{};
}

control::PushLimitParams push_limits(const loop::FirmwareConfig& f) {
  return control::push_limit_params(f.robot, f.stage2, f.stage1, f.planner.reference_accel_mps2);
}

loop::FirmwareConfig firmware_config(const RobotConfig& c) {
  loop::FirmwareConfig f;
  f.controller = c.controller;
  f.box_estimation = c.box_estimation;
  f.box.mass_kg = c.box_mass_kg;
  f.box.depth_m = c.box_depth_m;
  f.box.width_m = c.box_width_m;
  f.box.mu = c.box_mu;
  f.box.height_m = c.box_height_m;
  f.box_learning.balance = loop::BalanceModel::a1();  // the real robot's legs have mass
  f.robot.com_offset_body_m = control::RobotParams::a1_com_offset();  // and its trunk's off centre
  return f;
}

}  // namespace locopush::robot
