// wcet_report: the timing report of the firmware on the machine it runs on (host program).
//
//   wcet_report [--cycles N] --out DIR [--quick] [--no-callgrind] [--emulated] [--qemu CMD]
//               [--ftz-compare] [--no-ftz] [--robot-ipus R] [--robot-name TEXT]
//
// Runs the whole firmware in the simulated closed loop (test/sim/closed_loop.hpp) for N ticks,
// split over episodes that each start from boot: stand-up, balance, a walk to the box, pushes
// along a straight line, a curve and a zigzag, a path that ends, with faults (mocap blackouts,
// a NaN from the IMU, the box yanked away so contact is lost and the robot re-approaches), and
// every 90 ms (except while approaching the box) one MPC period with both solvers on their cap
// path (every solve runs all of its capped iterations). Every task's run time is taken from the
// executive's own measurement (TaskStats::last_ns) after every tick.
//
// The tool measures through the firmware's public measurement interface (loop::TaskProbe): the
// executive runs every due task through the probe, which runs it from one extern "C" function
// of this tool per task (locopush_wcet_task_<name>), so that the instruction counters attribute
// by the tool's own symbols and the stack paint starts from a known frame.
//
// Then: per-task statistics (stage 2 also per minor frame: its slices), a Gumbel fit to block
// maxima (test/bench/wcet/evt.hpp) for a pWCET at 1e-9 per run, the solvers' bound (iteration
// cap x worst measured iteration + set-up) against the schedule's constants, the sum of maxima
// and of bounds per minor frame, the 1 kHz task starts a solver would delay, stack use per task
// (a measured paint, and the static bound of the executive's entry from GCC's call graphs), the
// static memory (`size`), instructions per task and per frame at the cap path (callgrind on the
// x86-64 host, a second qemu's execution trace for the aarch64 build under qemu-user,
// test/bench/wcet/qemu_trace.hpp) and, from the aarch64 counts, the load on a named robot
// computer. With --ftz-compare a second pass runs every task without flush-to-zero, for the
// comparison of the tails. Writes DIR/wcet-report.{md,json}, DIR/wcet-histograms.json and a
// histogram PNG per task (plot_wcet.py next to this program). See docs/wcet.md.
#include "test/sim/closed_loop.hpp"

#include "firmware/loop/fp_env.hpp"
#include "test/bench/wcet/evt.hpp"
#include "test/bench/wcet/qemu_trace.hpp"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define LOCOPUSH_WCET_CALLGRIND 1
#else
#define LOCOPUSH_WCET_CALLGRIND 0
#endif

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#ifndef LOCOPUSH_WCET_BUILD_DIR
#define LOCOPUSH_WCET_BUILD_DIR ""
#endif
#ifndef LOCOPUSH_WCET_LIBRARIES
#define LOCOPUSH_WCET_LIBRARIES ""
#endif
#ifndef LOCOPUSH_WCET_SIZE_TOOL
#define LOCOPUSH_WCET_SIZE_TOOL "size"
#endif
#ifndef LOCOPUSH_WCET_TARGET
#define LOCOPUSH_WCET_TARGET "unknown"
#endif

using namespace locopush;
using loop::kSchedule;
using loop::kTaskCount;
using loop::Mode;
using loop::TaskId;
using RunFn = loop::TaskProbe::RunFn;

// ---- the tool's side of the measurement interface ----------------------------------------------
//
// One extern "C", noinline function per task: callgrind's inclusive count of the function and the
// qemu trace's attribution by symbol both see a task's run as the call of its function, whatever
// the firmware's own symbols are. Each writes a distinct constant before and after the call: the
// bodies differ (no identical-code folding merges them) and the call is not a tail call (the run
// returns into the function, then into the dispatcher, whose blocks end the run in the trace).
// Each also records the stack pointer at the call, where the stack paint measures from.

namespace {
inline std::uintptr_t stack_pointer() {
  std::uintptr_t sp;
#if defined(__x86_64__)
  asm volatile("mov %%rsp, %0" : "=r"(sp));
#elif defined(__aarch64__)
  asm volatile("mov %0, sp" : "=r"(sp));
#else
#error "stack_pointer: x86-64 and aarch64 only"
#endif
  return sp;
}
}  // namespace

extern "C" {
// The count driver's window markers: the qemu trace counter counts only between a TB of the
// first and one of the second (by symbol). Distinct bodies, so that no identical-code folding
// merges them; noinline and extern "C", so that each is a function of its own plain name.
volatile int locopush_wcet_marker_state = 0;
__attribute__((noinline)) void locopush_wcet_window_begin() { locopush_wcet_marker_state = 1; }
__attribute__((noinline)) void locopush_wcet_window_end() { locopush_wcet_marker_state = 2; }

volatile int locopush_wcet_running_task = -1;        ///< the task being run (-1: none)
volatile std::uintptr_t locopush_wcet_task_sp = 0;   ///< stack pointer at the task's call of run
volatile unsigned long locopush_wcet_dispatches = 0;
}

#define LOCOPUSH_WCET_TASK(NAME, INDEX)                                                                   \
  extern "C" __attribute__((noinline, noclone, used)) void locopush_wcet_task_##NAME(RunFn run, void* context, \
                                                                                     TaskId id) {         \
    locopush_wcet_running_task = INDEX;                                                                   \
    locopush_wcet_task_sp = stack_pointer();                                                              \
    run(context, id);                                                                                     \
    locopush_wcet_running_task = -1 - INDEX;                                                              \
  }
LOCOPUSH_WCET_TASK(read_inputs, 0)
LOCOPUSH_WCET_TASK(estimate, 1)
LOCOPUSH_WCET_TASK(safety, 2)
LOCOPUSH_WCET_TASK(leg_control, 3)
LOCOPUSH_WCET_TASK(write_motors, 4)
LOCOPUSH_WCET_TASK(log, 5)
LOCOPUSH_WCET_TASK(stage1_mpc, 6)
LOCOPUSH_WCET_TASK(stage2_mpc, 7)
#undef LOCOPUSH_WCET_TASK

namespace {
struct TaskFunction {
  const char* task;    ///< the schedule's name of the task
  const char* symbol;  ///< the tool's function for it (what the counters attribute by)
  void (*fn)(RunFn, void*, TaskId);
};
#define LOCOPUSH_WCET_ROW(NAME) {#NAME, "locopush_wcet_task_" #NAME, &locopush_wcet_task_##NAME}
/// In TaskId order; main() checks it against the schedule's names.
constexpr TaskFunction kTaskFunctions[kTaskCount] = {
    LOCOPUSH_WCET_ROW(read_inputs), LOCOPUSH_WCET_ROW(estimate),     LOCOPUSH_WCET_ROW(safety),
    LOCOPUSH_WCET_ROW(leg_control), LOCOPUSH_WCET_ROW(write_motors), LOCOPUSH_WCET_ROW(log),
    LOCOPUSH_WCET_ROW(stage1_mpc),  LOCOPUSH_WCET_ROW(stage2_mpc),
};
#undef LOCOPUSH_WCET_ROW
constexpr const char* kDispatchSymbol = "locopush_wcet_dispatch";
}  // namespace

extern "C" __attribute__((noinline, used)) void locopush_wcet_dispatch(int index, RunFn run, void* context,
                                                                       TaskId id) {
  kTaskFunctions[index].fn(run, context, id);
  locopush_wcet_dispatches = locopush_wcet_dispatches + 1;  // after the call: the run has ended
}

// The count drivers' solves of one problem per stage with the iteration cap at 0 and at the cap
// (on the cap path): the difference over the cap is the instructions of one iteration. One
// function each, and a separator between them that the trace counter treats as the executive.
extern "C" {
volatile int locopush_wcet_separator_state = 0;
__attribute__((noinline, used)) void locopush_wcet_separator() { locopush_wcet_separator_state += 1; }
}
#define LOCOPUSH_WCET_QP(NAME, QP, ITERATIONS)                                                              \
  extern "C" __attribute__((noinline, noclone, used)) void locopush_wcet_qp_##NAME(const void* problem,   \
                                                                                   void* workspace) {      \
    using Qp = locopush::control::QP;                                                                        \
    locopush::mpc::QpOptions o;                                                                            \
    o.warm_start = locopush::mpc::WarmStart::Cold;                                                         \
    o.max_iterations = ITERATIONS;                                                                         \
    Qp::solve(*static_cast<const Qp::Problem*>(problem), *static_cast<Qp::Workspace*>(workspace), o);      \
    locopush_wcet_separator_state = ITERATIONS;                                                            \
  }
LOCOPUSH_WCET_QP(stage1_k0, Stage1Qp, 0)
LOCOPUSH_WCET_QP(stage1_kcap, Stage1Qp, locopush::loop::kStage1Cap)
LOCOPUSH_WCET_QP(stage2_k0, Stage2Qp, 0)
LOCOPUSH_WCET_QP(stage2_kcap, Stage2Qp, locopush::loop::kStage2Cap)
#undef LOCOPUSH_WCET_QP
namespace {
/// The counted solves, in the order of Counts::qp.
constexpr const char* kQpSymbols[4] = {"locopush_wcet_qp_stage1_k0", "locopush_wcet_qp_stage1_kcap",
                                       "locopush_wcet_qp_stage2_k0", "locopush_wcet_qp_stage2_kcap"};
}  // namespace

namespace fs = std::filesystem;

namespace {

constexpr hal::TimeUs kSecond = 1000000;
constexpr double kExceedance = 1e-9;  ///< per run, for the pWCET
constexpr int kBurstPeriodTicks = 90; ///< one MPC period on the cap path every 90 ms
constexpr int kPeriod = loop::kMpcPeriodTicks;
constexpr int kFrames = loop::kHyperperiodTicks;
static_assert(kBurstPeriodTicks % kPeriod == 0, "a burst covers whole MPC periods");
constexpr int kStage1 = static_cast<int>(TaskId::Stage1);
constexpr int kStage2 = static_cast<int>(TaskId::Stage2);
// The qemu trace's count driver (worst_case_driver): a short setup, then a window at the cap
// path of three MPC periods (9 ticks), from a period's first frame.
constexpr int kTraceWindowTicks = 3 * kPeriod;
constexpr hal::TimeUs kTraceStandUpUs = 150000, kTraceBalanceUs = 50000, kTracePushUs = 30000;
constexpr int kCallgrindWindowTicks = 10 * kPeriod;
/// The instrumented pass (stack paint, underflow flags): this many ticks at most.
constexpr long kInstrumentedTicks = 80000;
/// Stack paint depth below the task's call [bytes]; a run that reaches the bottom is flagged.
constexpr std::size_t kPaintBytes = 64 * 1024;
constexpr std::uint64_t kPaintWord = 0x5ca1ab1e0ddba11ull;
/// The robot computer the aarch64 instruction counts are put on (docs/wcet.md says why).
constexpr double kDefaultRobotIpus = 1500.0;
constexpr const char* kDefaultRobotName =
    "Raspberry Pi 4 class: Cortex-A72 at 1.5 GHz (BCM2711), an assumed 1.0 instruction per cycle";

bool is_fast(const loop::TaskSpec& t) { return t.period_ticks == 1 && t.id != TaskId::Stage2; }
bool is_solver(const loop::TaskSpec& t) { return t.id == TaskId::Stage1 || t.id == TaskId::Stage2; }

// ---- options ----------------------------------------------------------------------------------

struct Options {
  long cycles = 0;  ///< 0: the default of the mode
  std::string out;
  bool quick = false;
  bool callgrind = true;
  bool emulated = false;
  bool ftz_compare = false;   ///< a second pass without flush-to-zero
  bool no_ftz = false;        ///< the main pass without flush-to-zero
  int passes = 3;             ///< timed passes of the same episodes (the first is the run; see repeat_floor)
  double robot_ipus = kDefaultRobotIpus;
  std::string robot_name = kDefaultRobotName;
  bool driver = false;        ///< internal: the short callgrind driver
  bool count_driver = false;  ///< internal: the short driver under qemu's execution trace
  std::string qemu;           ///< the emulator command for the count driver (see instructions)
};

void usage() {
  std::fprintf(stderr,
               "usage: wcet_report [--cycles N] --out DIR [--quick] [--no-callgrind] [--emulated] [--qemu CMD]\n"
               "                   [--ftz-compare] [--no-ftz] [--passes N] [--robot-ipus R] [--robot-name TEXT]\n");
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cycles" && i + 1 < argc) {
      o.cycles = std::atol(argv[++i]);
      if (o.cycles < 300) return false;
    } else if (a == "--out" && i + 1 < argc) {
      o.out = argv[++i];
    } else if (a == "--quick") {
      o.quick = true;
    } else if (a == "--no-callgrind") {
      o.callgrind = false;
    } else if (a == "--emulated") {
      o.emulated = true;
    } else if (a == "--ftz-compare") {
      o.ftz_compare = true;
    } else if (a == "--no-ftz") {
      o.no_ftz = true;
    } else if (a == "--passes" && i + 1 < argc) {
      o.passes = std::atoi(argv[++i]);
      if (o.passes < 1 || o.passes > 9) return false;
    } else if (a == "--robot-ipus" && i + 1 < argc) {
      o.robot_ipus = std::atof(argv[++i]);
      if (!(o.robot_ipus > 0.0)) return false;
    } else if (a == "--robot-name" && i + 1 < argc) {
      o.robot_name = argv[++i];
    } else if (a == "--callgrind-driver") {
      o.driver = true;
    } else if (a == "--count-driver") {
      o.count_driver = true;
    } else if (a == "--qemu" && i + 1 < argc) {
      o.qemu = argv[++i];
    } else {
      return false;
    }
  }
  return o.driver || o.count_driver || !o.out.empty();
}

// ---- episodes -----------------------------------------------------------------------------------

enum class PathKind { Straight, Curve, Zigzag, Short };

struct Episode {
  const char* name;
  PathKind path;
  double speed_mps;
  double gap_m;                 ///< head to box at the start (> 0: the robot walks there first)
  hal::TimeUs blackout_at_us;   ///< mocap blackout start, -1 none
  hal::TimeUs blackout_us;
  hal::TimeUs imu_nan_at_us;    ///< -1 none
  hal::TimeUs yank_at_us;       ///< box teleported (contact lost), -1 none
  double yank_dx_m, yank_dy_m;
  hal::TimeUs duration_us;
};

constexpr Episode kEpisodes[] = {
    {"straight, walk to the box, blackout, IMU NaN, yank", PathKind::Straight, 0.3, 0.4,
     8 * kSecond, 150000, 9 * kSecond, 12 * kSecond, 0.25, 0.10, 20 * kSecond},
    {"quarter circle, IMU NaN, yank, short blackout", PathKind::Curve, 0.25, 0.0, 14 * kSecond,
     80000, 5 * kSecond, 10 * kSecond, 0.0, -0.15, 20 * kSecond},
    {"zigzag 0.4/0.1 m/s, blackout", PathKind::Zigzag, 0.4, 0.2, 6 * kSecond, 60000, -1, -1, 0.0,
     0.0, 20 * kSecond},
    {"short path to its end (path done), yank", PathKind::Short, 0.2, 0.1, -1, 0, 3 * kSecond,
     7 * kSecond, 0.2, 0.0, 14 * kSecond},
};
constexpr int kEpisodeCount = static_cast<int>(sizeof(kEpisodes) / sizeof(kEpisodes[0]));

sim::ClosedLoopConfig episode_config(const Episode& e) {
  sim::ClosedLoopConfig c;
  c.plant.initial.box_gap_m = e.gap_m;
  const double x0 = 0.25 + 0.03 + e.gap_m + 0.2;  // head offset + radius + gap + half the depth
  std::vector<control::Waypoint> w;
  switch (e.path) {
    case PathKind::Straight:
      w = {{x0, 0.0, e.speed_mps}, {x0 + 8.0, 0.0, 0.0}};
      break;
    case PathKind::Curve: {
      const double r = 1.5;
      for (int i = 0; i <= 24; ++i) {
        const double a = 1.5707963267948966 * i / 24.0;
        w.push_back({x0 + r * std::sin(a), r * (1.0 - std::cos(a)), i < 24 ? e.speed_mps : 0.0});
      }
      w.back().speed_mps = e.speed_mps;  // on past the quarter, straight along +y
      w.push_back({x0 + r, r + 1.0, 0.0});
      break;
    }
    case PathKind::Zigzag:
      w = {{x0, 0.0, e.speed_mps},        {x0 + 1.0, 0.0, 0.1},      {x0 + 1.5, 0.4, e.speed_mps},
           {x0 + 2.5, 0.4, 0.1},          {x0 + 3.0, 0.0, e.speed_mps}, {x0 + 6.0, 0.0, 0.0}};
      break;
    case PathKind::Short:
      w = {{x0, 0.0, e.speed_mps}, {x0 + 1.0, 0.0, 0.0}};
      break;
  }
  c.path.set(w.data(), static_cast<int>(w.size()));
  if (e.blackout_at_us >= 0) {
    c.plant.mocap.blackout_from_us = e.blackout_at_us;
    c.plant.mocap.blackout_until_us = e.blackout_at_us + e.blackout_us;
  }
  c.plant.imu.nan_at_us = e.imu_nan_at_us;
  if (e.yank_at_us >= 0) {
    c.plant.yank.at_us = e.yank_at_us;
    c.plant.yank.dx_m = e.yank_dx_m;
    c.plant.yank.dy_m = e.yank_dy_m;
  }
  // Run times are measured on whatever machine this is: overruns are counted, but they must
  // not send the robot to Hold (or every slow machine would measure Hold instead of Push).
  c.firmware.supervisor.overrun_limit = 64;
  c.firmware.supervisor.overrun_window_ticks = 1;
  return c;
}

// ---- the probe ----------------------------------------------------------------------------------

enum class ProbeMode : std::uint8_t {
  Plain,         ///< the timed pass: dispatch only
  FtzOff,        ///< the timed comparison pass: flush-to-zero off around every task
  Instrumented,  ///< untimed: stack paint and the underflow flag around every task
};

volatile std::uintptr_t g_paint_low = 0;

/// Reads and clears the floating-point underflow flag (MXCSR.UE, FPSR.UFC): raised when a result
/// was subnormal, or, with flush-to-zero, was flushed to zero. A few instructions: cheap enough to
/// run inside the timed comparison pass.
inline bool take_underflow() {
#if defined(__x86_64__)
  const unsigned csr = _mm_getcsr();
  if ((csr & 0x10u) == 0) return false;
  _mm_setcsr(csr & ~0x10u);
  return true;
#elif defined(__aarch64__)
  std::uint64_t fpsr;
  asm volatile("mrs %0, fpsr" : "=r"(fpsr));
  if ((fpsr & 0x8u) == 0) return false;
  asm volatile("msr fpsr, %0" : : "r"(fpsr & ~std::uint64_t{0x8}));
  return true;
#endif
}

/// Fills kPaintBytes just below the caller's frame with kPaintWord (its own frame's array).
__attribute__((noinline)) void paint_stack() {
  volatile std::uint64_t area[kPaintBytes / sizeof(std::uint64_t)];
  for (std::size_t i = 0; i < kPaintBytes / sizeof(std::uint64_t); ++i) area[i] = kPaintWord;
  g_paint_low = reinterpret_cast<std::uintptr_t>(&area[0]);
}

/// The lowest address in [low, high) whose word is no longer the paint (high: none).
__attribute__((noinline)) std::uintptr_t lowest_touched(std::uintptr_t low, std::uintptr_t high) {
  const volatile std::uint64_t* p = reinterpret_cast<const volatile std::uint64_t*>(low);
  const volatile std::uint64_t* end = reinterpret_cast<const volatile std::uint64_t*>(high);
  while (p < end && *p == kPaintWord) ++p;
  return reinterpret_cast<std::uintptr_t>(p);
}

class WcetProbe final : public loop::TaskProbe {
 public:
  explicit WcetProbe(ProbeMode mode) : mode_(mode) {}

  void run_task(TaskId id, RunFn run, void* context) override {
    const int i = static_cast<int>(id);
    switch (mode_) {
      case ProbeMode::Plain:
        locopush_wcet_dispatch(i, run, context, id);
        return;
      case ProbeMode::FtzOff: {
        // Only the mode bits change (on x86 MXCSR holds the exception flags too: they stay).
        loop::set_fp_mode(loop::without_flush_to_zero(loop::fp_mode()));
        const bool before = take_underflow();
        locopush_wcet_dispatch(i, run, context, id);
        const bool underflow = take_underflow();
        loop::set_fp_mode(loop::with_flush_to_zero(loop::fp_mode()));
        ++runs[i];
        if (underflow) ++underflow_runs[i];
        (void)before;
        return;
      }
      case ProbeMode::Instrumented: {
        paint_stack();
        const std::uintptr_t low = g_paint_low;
        take_underflow();
        locopush_wcet_dispatch(i, run, context, id);
        const bool underflow = take_underflow();
        const std::uintptr_t sp = locopush_wcet_task_sp;
        const std::uintptr_t touched = lowest_touched(low, sp);
        ++runs[i];
        if (underflow) ++underflow_runs[i];
        if (sp > low) {
          stack_bytes[i] = std::max<long>(stack_bytes[i], static_cast<long>(sp - touched));
          if (touched == low) saturated[i] = true;
        }
        return;
      }
    }
  }

  // Instrumented pass results, per task.
  std::array<long, kTaskCount> stack_bytes{};
  std::array<bool, kTaskCount> saturated{};
  std::array<std::uint64_t, kTaskCount> runs{}, underflow_runs{};

 private:
  ProbeMode mode_;
};

// ---- what the run records ---------------------------------------------------------------------------

struct TaskSamples {
  std::vector<double> us;          ///< every run, in order
  std::vector<std::uint8_t> frame; ///< the minor frame of each run
  std::vector<int> iterations;     ///< stage tasks: solver iterations of the solve that ended (-1: none)
  std::vector<char> forced;        ///< the run was inside a cap burst
  std::vector<char> switched;      ///< the run's tick was disturbed (a context switch or a page fault)
  std::uint64_t overruns = 0;      ///< rounded to us and above the frame's budget, as the executive counts
};

template <class Item>
struct Reservoir {
  std::vector<Item> items;
  std::size_t capacity = 0;
  std::uint64_t seen = 0;
  std::mt19937_64 rng{12345};
  void offer(const Item& p) {
    ++seen;
    if (items.size() < capacity) {
      items.push_back(p);
      return;
    }
    std::uniform_int_distribution<std::uint64_t> d(0, seen - 1);
    const std::uint64_t j = d(rng);
    if (j < capacity) items[static_cast<std::size_t>(j)] = p;
  }
};

using Stage1Problem = control::Stage1Qp::Problem;
using Stage2Problem = control::Stage2Qp::Problem;
using Stage2Mpc = control::LocoMpc<control::Stage2Qp>;

/// A stage 1 solve on the cap path: its task time and its problem (for the set-up estimate).
struct Stage1Burst {
  double task_us = 0.0;
  Stage1Problem problem;
};

/// A robot's frame starts at its tick, or when the previous frame ends if that is later. The
/// timeline is followed twice, with all rows and with the 1 kHz rows only: a frame late in the
/// first and on time in the second was delayed by a solver.
struct Lateness {
  std::uint64_t late_frames = 0;            ///< frames that would start late, for any reason
  std::uint64_t late_by_solver_frames = 0;  ///< of those, late only because of solver rows
  double largest_delay_us = 0.0;
  double delay_all_us = 0.0, delay_fast_us = 0.0;  ///< how late the next frame starts

  /// A new timeline (an episode's first tick, or after a disturbed tick).
  void restart() { delay_all_us = delay_fast_us = 0.0; }
  /// One frame whose rows took total_us, of it fast_us in the 1 kHz rows.
  void frame(double total_us, double fast_us) {
    if (delay_all_us > 0.0) {
      ++late_frames;
      if (delay_fast_us <= 0.0) ++late_by_solver_frames;
    }
    largest_delay_us = std::max(largest_delay_us, delay_all_us);
    delay_all_us = std::max(0.0, delay_all_us + total_us - loop::kTickUs);
    delay_fast_us = std::max(0.0, delay_fast_us + fast_us - loop::kTickUs);
  }
};

struct RunRecord {
  bool repeat = false;                 ///< a repeat pass: task and tick times only (no solver samples)
  TaskSamples task[kTaskCount];
  std::vector<double> tick_us;         ///< sum of the tasks of each tick
  std::vector<double> tick_fast_us;    ///< of it, the 1 kHz rows
  std::vector<char> tick_first;        ///< the first tick of an episode (a timeline starts)
  std::vector<std::uint8_t> tick_frame;
  std::vector<char> tick_switched;     ///< the tick was disturbed (getrusage: a context switch or a page fault)
  std::uint64_t switched_ticks = 0;    ///< disturbed: a context switch or a page fault
  std::uint64_t cswitch_ticks = 0, fault_ticks = 0;
  std::uint64_t mode_ticks[loop::kModeCount] = {};
  std::map<unsigned, std::uint64_t> contact_patterns;  ///< stance bitmask -> ticks (walking)
  std::uint64_t stage1_solves = 0, stage2_solves = 0;
  std::uint64_t stage1_forced = 0, stage2_forced = 0;            ///< cap-path solves
  std::uint64_t stage1_forced_at_cap = 0, stage2_forced_at_cap = 0;
  int stage1_forced_min_iterations = 1 << 30, stage2_forced_min_iterations = 1 << 30;
  std::map<std::string, std::uint64_t> stage2_forced_status;    ///< status of the replayed cap-path solves
  std::uint64_t stage1_failed_free = 0, stage2_failed_free = 0;  ///< unsolved outside the bursts
  // Lateness (a robot's frames start at the tick or when the previous one ends, if later).
  Lateness lateness;
  std::uint64_t fast_overruns = 0;          ///< 1 kHz task runs above their budget
  // The same over the ticks the thread ran through (a disturbed tick starts the timeline anew).
  Lateness lateness_clean;
  std::uint64_t fast_overruns_clean = 0;
  std::uint64_t falls = 0, episodes = 0;
  std::map<std::string, std::uint32_t> faults;
  std::vector<std::string> episode_lines;
  Reservoir<Stage1Problem> problems1;
  Reservoir<Stage2Problem> problems2;
  Reservoir<Stage1Burst> bursts1;
  std::vector<double> stage2_setup_us, stage2_finish_us;  ///< per cap-path solve, from its slices (clean periods)
  std::array<std::uint64_t, kTaskCount> probe_runs{}, underflow_runs{};  ///< the pass without flush-to-zero
};

bool burst_at(std::uint32_t tick) { return tick % kBurstPeriodTicks < static_cast<std::uint32_t>(kPeriod); }

std::string status_name(mpc::QpStatus s) {
  switch (s) {
    case mpc::QpStatus::Solved: return "solved";
    case mpc::QpStatus::IterationCap: return "iteration_cap";
    case mpc::QpStatus::PrimalInfeasible: return "primal_infeasible";
    case mpc::QpStatus::NumericalFailure: return "numerical_failure";
    case mpc::QpStatus::BadInput: return "bad_input";
  }
  return "unknown";
}

/// Runs the rest of a stage-2 solve on a copy of the solver (its iterates are those of the
/// firmware's own, whatever the slicing), for the iterations and the status of a cap-path solve,
/// which the firmware does not release when the solve fails.
mpc::QpResult replay_stage2(Stage2Mpc& copy) {
  Stage2Mpc::Output out;
  loop::FlushToZeroScope ftz;
  copy.resume(loop::kStage2Cap, out);
  return out.qp;
}

void run_episode(const Episode& e, long ticks, RunRecord& r, ProbeMode mode) {
  auto loop = std::make_unique<sim::ClosedLoop>(episode_config(e));
  if (loop->config_error() != nullptr) {
    std::fprintf(stderr, "wcet_report: episode config: %s\n", loop->config_error());
    std::exit(1);
  }
  auto& fw = loop->firmware();
  WcetProbe probe(mode);
  fw.set_probe(&probe);
  const bool main_pass = mode != ProbeMode::Instrumented && !r.repeat;
  long damping_ticks = 0;
  long done = 0;
  r.lateness.restart();
  r.lateness_clean.restart();
  bool period_forced = false, period_clean = true;
  double slice_us[kPeriod] = {};
  std::unique_ptr<Stage2Mpc> replay;
  for (; done < ticks; ++done) {
    const std::uint32_t k = fw.ticks();
    const std::uint32_t frame = k % kFrames;
    const std::uint32_t phase = k % kPeriod;
    // A burst is one whole MPC period on the cap path. Not while approaching: there stage 2's
    // failures are never reset (only stage 1's plans do, in Push), so bursts 90 ms apart would
    // add up to a SolverFailed hold on every walk.
    if (phase == 0) period_forced = burst_at(k) && fw.mode() != Mode::Approach;
    const bool forced = period_forced;
    fw.force_solver_iteration_cap(forced);
    const loop::FirmwareCounters before = fw.counters();
    rusage ru0{}, ru1{};
    getrusage(RUSAGE_THREAD, &ru0);
    loop->tick();
    getrusage(RUSAGE_THREAD, &ru1);
    // A disturbed tick: the thread was switched out (another thread ran on its CPU) or took a page
    // fault (each episode's firmware is a fresh object; the robot prefaults and locks its memory).
    const bool cswitch = ru1.ru_nvcsw + ru1.ru_nivcsw != ru0.ru_nvcsw + ru0.ru_nivcsw;
    const bool faulted = ru1.ru_minflt + ru1.ru_majflt != ru0.ru_minflt + ru0.ru_majflt;
    const bool switched = cswitch || faulted;
    if (cswitch) ++r.cswitch_ticks;
    if (faulted) ++r.fault_ticks;
    if (phase == 0) period_clean = true;
    period_clean = period_clean && !switched;
    const loop::FirmwareCounters& after = fw.counters();
    const bool solved1 = after.stage1_solves + after.stage1_failures != before.stage1_solves + before.stage1_failures;
    const bool solved2 = after.stage2_solves + after.stage2_failures != before.stage2_solves + before.stage2_failures;
    const bool stage2_ok = after.stage2_solves != before.stage2_solves;
    double total = 0.0, fast = 0.0;
    for (const loop::TaskSpec& t : kSchedule) {
      if (!loop::runs_in(t, frame)) continue;
      const int i = static_cast<int>(t.id);
      const std::int64_t ns = fw.stats(t.id).last_ns;
      const double us = static_cast<double>(ns) * 1e-3;
      TaskSamples& s = r.task[i];
      s.us.push_back(us);
      s.frame.push_back(static_cast<std::uint8_t>(frame));
      s.forced.push_back(forced ? 1 : 0);
      s.switched.push_back(switched ? 1 : 0);
      int its = -1;
      if (t.id == TaskId::Stage1 && solved1) its = fw.contact_plan().qp.iterations;
      if (t.id == TaskId::Stage2 && solved2 && stage2_ok) its = fw.stage2_output().qp.iterations;
      s.iterations.push_back(its);
      const bool over = static_cast<std::uint32_t>((ns + 500) / 1000) > loop::task_budget_us(t, frame);
      if (over) ++s.overruns;
      if (over && is_fast(t)) ++r.fast_overruns;
      if (over && is_fast(t) && !switched) ++r.fast_overruns_clean;
      total += us;
      if (is_fast(t)) fast += us;
    }
    r.tick_us.push_back(total);
    r.tick_fast_us.push_back(fast);
    r.tick_first.push_back(done == 0 ? 1 : 0);
    r.tick_frame.push_back(static_cast<std::uint8_t>(frame));
    r.tick_switched.push_back(switched ? 1 : 0);
    if (switched) ++r.switched_ticks;
    r.lateness.frame(total, fast);
    if (switched) {
      r.lateness_clean.restart();
    } else {
      r.lateness_clean.frame(total, fast);
    }

    if (main_pass) {
      slice_us[phase] = r.task[kStage2].us.back();
      if (forced && phase == 0 && fw.stage2_mpc().in_progress()) replay = std::make_unique<Stage2Mpc>(fw.stage2_mpc());
      if (solved1) {
        ++r.stage1_solves;
        const mpc::QpResult& q = fw.contact_plan().qp;
        if (forced) {
          ++r.stage1_forced;
          if (q.iterations == loop::kStage1Cap) ++r.stage1_forced_at_cap;
          r.stage1_forced_min_iterations = std::min(r.stage1_forced_min_iterations, q.iterations);
          if (!switched) r.bursts1.offer({r.task[kStage1].us.back(), fw.stage1_optimizer().problem()});
        } else {
          if (q.status != mpc::QpStatus::Solved) ++r.stage1_failed_free;
          r.problems1.offer(fw.stage1_optimizer().problem());
        }
      }
      if (solved2) {
        ++r.stage2_solves;
        if (forced) {
          ++r.stage2_forced;
          // The three slices of this solve: set-up and the last frame's extra from the middle one
          // (only from periods the thread ran through).
          if (period_clean) {
            r.stage2_setup_us.push_back(slice_us[0] - slice_us[1] * loop::kStage2SliceIterations[0] /
                                                          loop::kStage2SliceIterations[1]);
            r.stage2_finish_us.push_back(slice_us[kPeriod - 1] - slice_us[1] *
                                                                     loop::kStage2SliceIterations[kPeriod - 1] /
                                                                     loop::kStage2SliceIterations[1]);
          }
          if (replay) {
            const mpc::QpResult q = replay_stage2(*replay);
            ++r.stage2_forced_status[status_name(q.status)];
            if (q.iterations == loop::kStage2Cap) ++r.stage2_forced_at_cap;
            r.stage2_forced_min_iterations = std::min(r.stage2_forced_min_iterations, q.iterations);
            r.task[kStage2].iterations.back() = q.iterations;
          } else {
            r.stage2_forced_min_iterations = 0;  // began outside the burst: not a cap-path solve
          }
        } else {
          if (!stage2_ok || fw.stage2_output().qp.status != mpc::QpStatus::Solved) ++r.stage2_failed_free;
          r.problems2.offer(fw.stage2_mpc().problem());
        }
      }
      if (phase + 1 == static_cast<std::uint32_t>(kPeriod)) replay.reset();
    }
    const Mode m = fw.mode();
    ++r.mode_ticks[static_cast<int>(m)];
    loop::LogRow row;
    while (fw.log().pop(row)) {
      if (m == Mode::Push || m == Mode::Approach) ++r.contact_patterns[row.contacts];
    }
    if (m == Mode::Damping) {
      if (++damping_ticks > 500) {
        ++done;
        break;  // the episode is over: go on with the next
      }
    }
  }
  if (loop->plant().truth().fell) ++r.falls;
  for (int f = 0; f < loop::kFaultCount; ++f) {
    const std::uint32_t n = fw.supervisor().fault_count(static_cast<loop::Fault>(f));
    if (n > 0) r.faults[loop::to_string(static_cast<loop::Fault>(f))] += n;
  }
  char line[256];
  std::snprintf(line, sizeof line, "%s: %.1f s, ended in %s, box at (%.2f, %.2f), %s", e.name,
                static_cast<double>(done) * 1e-3, loop::to_string(fw.mode()),
                loop->plant().truth().box.x_m, loop->plant().truth().box.y_m,
                loop->plant().truth().fell ? "fell" : "did not fall");
  r.episode_lines.push_back(line);
  ++r.episodes;
  for (int i = 0; i < kTaskCount; ++i) {
    r.probe_runs[static_cast<std::size_t>(i)] += probe.runs[static_cast<std::size_t>(i)];
    r.underflow_runs[static_cast<std::size_t>(i)] += probe.underflow_runs[static_cast<std::size_t>(i)];
  }
  fw.set_probe(nullptr);
}

/// The instrumented pass: the same episodes, every task run with the stack paint and the
/// underflow flag around it (its times are not used).
struct Instrumented {
  std::array<long, kTaskCount> stack_bytes{};
  std::array<bool, kTaskCount> saturated{};
  std::array<std::uint64_t, kTaskCount> runs{}, underflow_runs{};
  long ticks = 0;
};

Instrumented run_instrumented(long ticks) {
  Instrumented out;
  long left = ticks;
  for (int e = 0; left > 0; e = (e + 1) % kEpisodeCount) {
    const long n = std::min<long>(left, kEpisodes[e].duration_us / loop::kTickUs);
    auto loop = std::make_unique<sim::ClosedLoop>(episode_config(kEpisodes[e]));
    auto& fw = loop->firmware();
    WcetProbe probe(ProbeMode::Instrumented);
    fw.set_probe(&probe);
    bool period_forced = false;
    long done = 0, damping_ticks = 0;
    for (; done < n; ++done) {
      const std::uint32_t k = fw.ticks();
      if (k % kPeriod == 0) period_forced = burst_at(k) && fw.mode() != Mode::Approach;
      fw.force_solver_iteration_cap(period_forced);
      loop->tick();
      if (fw.mode() == Mode::Damping && ++damping_ticks > 500) {
        ++done;
        break;  // as the timed pass: the episode is over
      }
    }
    for (int i = 0; i < kTaskCount; ++i) {
      out.stack_bytes[i] = std::max(out.stack_bytes[i], probe.stack_bytes[i]);
      out.saturated[i] = out.saturated[i] || probe.saturated[i];
      out.runs[i] += probe.runs[i];
      out.underflow_runs[i] += probe.underflow_runs[i];
    }
    out.ticks += done;
    left -= std::max<long>(done, 1);
    fw.set_probe(nullptr);
  }
  return out;
}

// ---- the solvers' bound ------------------------------------------------------------------------------

struct SolverSweep {
  int cap = 0;
  std::size_t problems = 0;
  double fixed_us = 0.0;           ///< worst T(0): start, one evaluation, the cap's check, cold or warm
  double per_iteration_us = 0.0;   ///< worst per-problem slope of T(k) over k
  double median_iteration_us = 0.0;///< median of the per-problem slopes
  double largest_increment_us = 0.0;  ///< largest single T(k) - T(k-1) (shows the timer noise)
  int early_stops = 0;             ///< problems whose solve ended before the cap (should be none)
  std::vector<double> slopes;      ///< every problem's iteration cost, sorted [us]
  std::vector<std::pair<int, double>> by_free_inputs;  ///< (free inputs over the horizon, iteration us)
};

/// Inputs the problem leaves free over its horizon (a fixed one, lbu == ubu, is a swing foot's force).
template <class Problem>
int free_inputs(const Problem& p) {
  int n = 0;
  for (const auto& row_l : p.lbu) {
    const std::size_t k = static_cast<std::size_t>(&row_l - &p.lbu[0]);
    for (std::size_t i = 0; i < sizeof(row_l) / sizeof(row_l[0]); ++i) n += row_l[i] != p.ubu[k][i] ? 1 : 0;
  }
  return n;
}

/// Re-solves each problem on the cap path with the iteration cap set to k = 0..cap, the fastest
/// of `repeats` solves per k. One problem's iteration cost is the least-squares slope of T(k)
/// (robust to a single preempted k); its fixed cost T(0), or the warm start's, whichever is
/// larger. A solve that stops before k iterations ends that problem's series there.
template <class Qp>
SolverSweep sweep_solver(const std::vector<typename Qp::Problem>& problems, int cap, int repeats) {
  using Clock = std::chrono::steady_clock;
  loop::FlushToZeroScope ftz;  // as the control thread runs
  SolverSweep b;
  b.cap = cap;
  b.problems = problems.size();
  auto ws = std::make_unique<typename Qp::Workspace>();
  ws->set_cap_path(true);
  std::vector<double> slopes;
  std::vector<double> t;
  for (const auto& p : problems) {
    t.clear();
    for (int k = 0; k <= cap; ++k) {
      double best = 1e300;
      bool early = false;
      for (int r = 0; r < repeats; ++r) {
        mpc::QpOptions o;
        o.warm_start = mpc::WarmStart::Cold;
        o.max_iterations = k;
        const auto t0 = Clock::now();
        const mpc::QpResult res = Qp::solve(p, *ws, o);
        const auto t1 = Clock::now();
        best = std::min(best, std::chrono::duration<double, std::micro>(t1 - t0).count());
        early = early || res.iterations < k;
      }
      if (early) {
        ++b.early_stops;
        break;
      }
      t.push_back(best);
    }
    // The warm start's fixed cost: warm from a solve of the same problem, no iteration.
    double warm = 1e300;
    for (int r = 0; r < repeats; ++r) {
      mpc::QpOptions o;
      o.max_iterations = cap;
      Qp::solve(p, *ws, o);
      o.warm_start = mpc::WarmStart::Warm;
      o.max_iterations = 0;
      const auto t0 = Clock::now();
      Qp::solve(p, *ws, o);
      warm = std::min(warm, std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    b.fixed_us = std::max({b.fixed_us, t.empty() ? 0.0 : t[0], warm});
    if (t.size() < 3) continue;
    const double n = static_cast<double>(t.size());
    double km = 0.0, tm = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      km += static_cast<double>(k) / n;
      tm += t[k] / n;
    }
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      sxy += (static_cast<double>(k) - km) * (t[k] - tm);
      sxx += (static_cast<double>(k) - km) * (static_cast<double>(k) - km);
      if (k > 0) b.largest_increment_us = std::max(b.largest_increment_us, t[k] - t[k - 1]);
    }
    slopes.push_back(sxy / sxx);
    b.by_free_inputs.emplace_back(free_inputs(p), sxy / sxx);
  }
  if (!slopes.empty()) {
    std::sort(slopes.begin(), slopes.end());
    b.per_iteration_us = slopes.back();
    b.median_iteration_us = wcet::sorted_quantile(slopes, 0.5);
  }
  b.slopes = slopes;
  return b;
}

/// The QP solve of `p` on the cap path with all its iterations, the fastest of `repeats` [us].
template <class Qp>
double cap_path_solve_us(const typename Qp::Problem& p, typename Qp::Workspace& ws, int repeats) {
  using Clock = std::chrono::steady_clock;
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    mpc::QpOptions o;
    o.warm_start = mpc::WarmStart::Cold;
    const auto t0 = Clock::now();
    Qp::solve(p, ws, o);
    best = std::min(best, std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  return best;
}

double quantile_of(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return wcet::sorted_quantile(v, q);
}

/// What the report says of one solver stage: measured costs, the bound, and the schedule's
/// constants they are checked against.
struct SolverReport {
  int stage = 0;
  const char* task = "";
  int cap = 0;
  SolverSweep sweep;
  double setup_us = NAN;     ///< the task's work besides the iterations, in its first frame
  double finish_us = 0.0;    ///< stage 2: the last frame's work besides its iterations
  const char* setup_method = "";
  // In situ (cap-path solves of undisturbed periods): median and 99th percentile.
  double setup_median_us = NAN, setup_p99_us = NAN, finish_median_us = NAN, finish_p99_us = NAN;
  std::size_t setup_samples = 0;
  // From the instruction counts: one iteration, the set-up and the end, and those at the worst
  // iteration's rate (us per instruction of the worst iteration).
  double iteration_instructions = -1.0, setup_instructions = -1.0, finish_instructions = -1.0;
  double setup_from_instructions_us = NAN, finish_from_instructions_us = NAN;
  double bound_us = NAN;     ///< setup + cap x worst iteration (+ finish)
  std::uint32_t schedule_iteration_us = 0, schedule_setup_us = 0;
  bool iteration_within_schedule = false, setup_within_schedule = false;
  // The cap path as run.
  std::uint64_t forced_solves = 0, forced_at_cap = 0;
  int cap_path_iterations = -1;      ///< the fewest iterations any cap-path solve ran (the cap, or less)
  double cap_path_instructions = -1; ///< one whole cap-path solve (stage 2: its three slices)
  std::string counted_iterations;    ///< the counted window's solves, as the driver saw them
};

// ---- per-task statistics -----------------------------------------------------------------------------

struct Stats {
  std::size_t samples = 0;
  double min_us = 0, median_us = 0, p99_us = 0, p999_us = 0, max_us = 0, mean_us = 0;
  std::uint64_t overruns = 0;
};

Stats stats_of(std::vector<double> v) {
  Stats s;
  s.samples = v.size();
  if (v.empty()) return s;
  s.mean_us = wcet::mean(v);
  std::sort(v.begin(), v.end());
  s.min_us = v.front();
  s.max_us = v.back();
  s.median_us = wcet::sorted_quantile(v, 0.5);
  s.p99_us = wcet::sorted_quantile(v, 0.99);
  s.p999_us = wcet::sorted_quantile(v, 0.999);
  return s;
}

struct TaskReport {
  const loop::TaskSpec* spec = nullptr;
  Stats all;
  std::array<Stats, kFrames> frame{};      ///< the runs in each minor frame
  std::array<bool, kFrames> runs_in{};
  // EVT
  std::size_t block = 0, blocks = 0;
  wcet::Gumbel fit;
  wcet::FitQuality quality;
  double lag1 = 0.0;
  wcet::RunsTest runs;
  double evt_us = 0.0;    ///< the fit's 1e-9 quantile
  double pwcet_us = 0.0;  ///< max(evt_us, max_us)
  // stage tasks
  double max_forced_us = 0.0, max_unforced_us = 0.0;
  int max_iterations_seen = 0;
  // stack, floating point
  long stack_bytes = -1;     ///< measured (paint), deepest run of the instrumented pass
  bool stack_saturated = false;
  std::uint64_t instrumented_runs = 0, underflow_runs = 0;
  // instructions (< 0 unknown): largest per run, and per frame
  double instructions = -1.0;
  std::array<double, kFrames> instructions_frame{-1.0, -1.0, -1.0};
  // the per-frame bound (fast tasks: the pWCET; solvers: from SolverReport)
  std::array<double, kFrames> bound_us{};
};

/// The runs of the undisturbed ticks (no context switch, no page fault).
TaskSamples clean_of(const TaskSamples& s) {
  TaskSamples c;
  for (std::size_t i = 0; i < s.us.size(); ++i) {
    if (s.switched[i]) continue;
    c.us.push_back(s.us[i]);
    c.frame.push_back(s.frame[i]);
    c.iterations.push_back(s.iterations[i]);
    c.forced.push_back(s.forced[i]);
    c.switched.push_back(0);
  }
  return c;
}

/// Whether a repeat pass ran what the first pass ran: the same runs of every task in the same
/// frames and bursts, the same ticks in every mode, the same stance patterns. Empty if so.
std::string passes_differ(const RunRecord& first, const RunRecord& again) {
  if (first.tick_us.size() != again.tick_us.size()) return "a different number of ticks";
  for (int i = 0; i < kTaskCount; ++i) {
    const TaskSamples &a = first.task[i], &b = again.task[i];
    if (a.frame != b.frame || a.forced != b.forced) return std::string("other runs of ") + kSchedule[static_cast<std::size_t>(i)].name;
  }
  for (int m = 0; m < loop::kModeCount; ++m) {
    if (first.mode_ticks[m] != again.mode_ticks[m]) return "other ticks per mode";
  }
  if (first.contact_patterns != again.contact_patterns) return "other stance patterns";
  if (first.falls != again.falls || first.faults != again.faults) return "other falls or faults";
  return "";
}

/// The repeat floor of one task: run by run, the least time over the passes in which that run's
/// tick was undisturbed (a run disturbed in every pass stays disturbed, at its least time). The
/// closed loop is deterministic (passes_differ checks it), so every pass runs the same task on the
/// same data at the same point of the run; what differs between passes came from outside the task:
/// the hypervisor's pauses, interrupts, other threads. The minimum keeps the task's own variation
/// (its paths, its data, its caches as the schedule leaves them), which repeats in every pass.
TaskSamples repeat_floor(const std::vector<const RunRecord*>& passes, int task) {
  const TaskSamples& first = passes.front()->task[task];
  TaskSamples f = first;
  for (std::size_t j = 0; j < first.us.size(); ++j) {
    double best_clean = std::numeric_limits<double>::infinity(), best_any = best_clean;
    for (const RunRecord* p : passes) {
      const TaskSamples& s = p->task[task];
      best_any = std::min(best_any, s.us[j]);
      if (!s.switched[j]) best_clean = std::min(best_clean, s.us[j]);
    }
    const bool clean = std::isfinite(best_clean);
    f.us[j] = clean ? best_clean : best_any;
    f.switched[j] = clean ? 0 : 1;
  }
  return f;
}

TaskReport summarise(const loop::TaskSpec& spec, const TaskSamples& s) {
  TaskReport t;
  t.spec = &spec;
  t.all = stats_of(s.us);
  t.all.overruns = s.overruns;
  for (int f = 0; f < kFrames; ++f) {
    t.runs_in[static_cast<std::size_t>(f)] = loop::runs_in(spec, static_cast<std::uint32_t>(f));
    std::vector<double> v;
    std::uint64_t over = 0;
    for (std::size_t i = 0; i < s.us.size(); ++i) {
      if (s.frame[i] != f) continue;
      v.push_back(s.us[i]);
      // As the executive counts: the time rounded to whole microseconds above the budget.
      if (std::lround(s.us[i]) > static_cast<long>(loop::task_budget_us(spec, static_cast<std::uint32_t>(f)))) ++over;
    }
    t.frame[static_cast<std::size_t>(f)] = stats_of(v);
    t.frame[static_cast<std::size_t>(f)].overruns = over;
  }
  if (s.us.empty()) return t;
  // Blocks: at least 20 runs, and about 200 blocks when there are enough runs.
  t.block = std::max<std::size_t>(20, s.us.size() / 200);
  const std::vector<double> maxima = wcet::block_maxima(s.us, t.block);
  t.blocks = maxima.size();
  t.fit = wcet::fit_gumbel(maxima);
  t.quality = wcet::fit_quality(maxima, t.fit);
  t.lag1 = wcet::lag1_autocorrelation(maxima);
  t.runs = wcet::runs_test(maxima);
  t.evt_us = t.fit.ok ? wcet::pwcet(t.fit, kExceedance, t.block) : t.all.max_us;
  t.pwcet_us = std::max(t.evt_us, t.all.max_us);
  for (std::size_t i = 0; i < s.us.size(); ++i) {
    if (s.forced[i]) t.max_forced_us = std::max(t.max_forced_us, s.us[i]);
    else t.max_unforced_us = std::max(t.max_unforced_us, s.us[i]);
    t.max_iterations_seen = std::max(t.max_iterations_seen, s.iterations[i]);
  }
  return t;
}

// ---- stack: the static bound from GCC's call graphs (*.ci) ---------------------------------------------

struct CallGraph {
  std::map<std::string, long> frame;                   ///< function -> own frame [bytes]
  std::map<std::string, std::string> label;            ///< function -> demangled name
  std::map<std::string, std::set<std::string>> calls;  ///< function -> callees
  std::set<std::string> from_hal;                      ///< defined in a hal/ object
  std::size_t files = 0;
  std::vector<std::string> missing;  ///< objects with a stack-usage file but no call graph
};

std::string strip_file(const std::string& title) {
  // Local and comdat symbols are titled "<file>:<symbol>".
  const std::size_t z = title.find(":_Z");
  return z == std::string::npos ? title : title.substr(z + 1);
}

std::string quoted_after(const std::string& line, const char* key, std::size_t from = 0) {
  const std::size_t k = line.find(key, from);
  if (k == std::string::npos) return {};
  const std::size_t a = line.find('"', k + std::strlen(key));
  if (a == std::string::npos) return {};
  std::size_t b = a + 1;
  std::string out;
  while (b < line.size() && line[b] != '"') {
    if (line[b] == '\\' && b + 1 < line.size()) {
      out += line[b];
      out += line[b + 1];
      b += 2;
      continue;
    }
    out += line[b++];
  }
  return out;
}

CallGraph read_call_graphs(const std::string& build_dir) {
  CallGraph g;
  for (const char* sub : {"firmware", "mpc", "hal"}) {
    const fs::path root = fs::path(build_dir) / sub;
    std::error_code ec;
    if (!fs::exists(root, ec)) continue;
    for (auto it = fs::recursive_directory_iterator(root, ec); it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      if (ec) break;
      if (it->path().extension() == ".su" && it->path().string().find("/hal/sim/") == std::string::npos) {
        // GCC writes both beside the object; a compiler cache may restore the object and its .su
        // without the .ci (ccache 4.7 does), and the graph would then miss the object's functions.
        fs::path ci = it->path();
        ci.replace_extension(".ci");
        if (!fs::exists(ci, ec)) g.missing.push_back(fs::relative(it->path(), build_dir, ec).string());
      }
      if (it->path().extension() != ".ci") continue;
      const std::string p = it->path().string();
      if (p.find("/hal/sim/") != std::string::npos) continue;  // simulation backends
      const bool hal = std::string(sub) == "hal";
      ++g.files;
      std::ifstream in(p);
      std::string line;
      while (std::getline(in, line)) {
        if (line.rfind("node:", 0) == 0) {
          const std::string title = strip_file(quoted_after(line, "title:"));
          const std::string lab = quoted_after(line, "label:");
          const std::size_t bytes = lab.rfind(" bytes (");
          if (bytes == std::string::npos) continue;  // declared here, defined elsewhere
          std::size_t digits = bytes;
          while (digits > 0 && std::isdigit(static_cast<unsigned char>(lab[digits - 1]))) --digits;
          const long n = std::atol(lab.substr(digits, bytes - digits).c_str());
          g.frame[title] = std::max(g.frame.count(title) ? g.frame[title] : 0L, n);
          g.label[title] = lab.substr(0, lab.find("\\n"));
          if (hal) g.from_hal.insert(title);
        } else if (line.rfind("edge:", 0) == 0) {
          const std::string from = strip_file(quoted_after(line, "sourcename:"));
          const std::string to = strip_file(quoted_after(line, "targetname:"));
          if (!from.empty() && !to.empty()) g.calls[from].insert(to);
        }
      }
    }
  }
  return g;
}

/// Depth of the deepest path from a function: its frame plus its deepest callee. An indirect
/// call counts as `indirect` (or `firmware_indirect` inside a member of the Firmware class,
/// whose indirect calls include the executive's table of task functions).
struct StackWalk {
  explicit StackWalk(const CallGraph& graph) : g(graph) {}
  const CallGraph& g;
  long indirect = 0;
  long firmware_indirect = 0;
  std::set<std::string> firmware_members;
  std::map<std::string, long> memo;
  std::set<std::string> on_path;
  std::set<std::string> unknown;  ///< callees without a frame (libc, libm)
  bool cycle = false;

  long depth(const std::string& f) {
    if (auto it = memo.find(f); it != memo.end()) return it->second;
    if (on_path.count(f)) {
      cycle = true;
      return 0;
    }
    on_path.insert(f);
    const auto fr = g.frame.find(f);
    const long own = fr == g.frame.end() ? 0 : fr->second;
    if (fr == g.frame.end()) unknown.insert(f);
    long deepest = 0;
    if (auto c = g.calls.find(f); c != g.calls.end()) {
      for (const std::string& callee : c->second) {
        if (callee == "__indirect_call") {
          deepest = std::max(deepest, firmware_members.count(f) ? firmware_indirect : indirect);
        } else {
          deepest = std::max(deepest, depth(callee));
        }
      }
    }
    on_path.erase(f);
    return memo[f] = own + deepest;
  }
};

struct StackReport {
  std::size_t files = 0;
  long hal_bound = 0;          ///< what a HAL interface call may add
  std::string hal_from;
  long task_bound = 0;         ///< what the executive's indirect task call may add
  long entry_bound = -1;       ///< deepest path from the executive's entries (run, the probe's run pointer)
  std::string entry_from;
  long executive_bytes = 0;    ///< tick()'s own frame, above every task
  bool cycle = false;
  std::size_t unknown = 0;
  std::vector<std::string> missing;  ///< objects without a call graph: the bound is then incomplete
  bool complete() const { return files > 0 && missing.empty(); }
};

/// The static bound of a task run through the measurement interface, without the firmware's
/// private names: the Firmware class's members are found by their class, the entries by their
/// signatures (`run(TaskId)`, and a static member of the probe's RunFn shape
/// `(void*, TaskId)`), the executive table's targets by the table's member-pointer type
/// (`void ()`). An indirect call inside a Firmware member counts as the deeper of a HAL call
/// and any `void ()` member; elsewhere as the deepest robot-side HAL implementation.
StackReport stack_bound(const std::string& build_dir) {
  StackReport sr;
  const CallGraph g = read_call_graphs(build_dir);
  sr.files = g.files;
  sr.missing = g.missing;
  if (g.files == 0) return sr;
  const std::string cls = "locopush::loop::Firmware<";
  std::set<std::string> members, void_members, entries;
  std::string tick;
  for (const auto& [f, lab] : g.label) {
    const std::size_t c = lab.find(cls);
    if (c == std::string::npos) continue;
    const std::size_t open = lab.find('(', c);
    const std::size_t close = open == std::string::npos ? open : lab.find(')', open);
    if (close == std::string::npos) continue;
    const std::size_t name_end = open;
    const std::size_t name_start = lab.rfind("::", name_end);
    const std::string name = lab.substr(name_start + 2, name_end - name_start - 2);
    const std::string params = lab.substr(open + 1, close - open - 1);
    const std::string after = lab.substr(close + 1, 8);
    members.insert(f);
    if (name == "tick" && params.empty()) {
      tick = f;
      continue;
    }
    if (lab.rfind("void ", 0) == 0 && params.empty() && after.rfind(" const", 0) != 0 && name != "Firmware" &&
        name[0] != '~') {
      void_members.insert(f);
    }
    if (params == "locopush::loop::TaskId" || params == "void*, locopush::loop::TaskId") entries.insert(f);
  }
  {
    StackWalk w(g);
    for (const std::string& f : g.from_hal) {
      const std::string& lab = g.label.at(f);
      for (const char* m : {"::receive(", "::send(", "::read(", "::now_us("}) {
        if (lab.find(m) == std::string::npos) continue;
        const long d = w.depth(f);
        if (d > sr.hal_bound) {
          sr.hal_bound = d;
          sr.hal_from = lab;
        }
      }
    }
  }
  // First the task functions with their HAL calls, then the entries with the task call bounded.
  {
    StackWalk w(g);
    w.indirect = w.firmware_indirect = sr.hal_bound;
    for (const std::string& f : void_members) sr.task_bound = std::max(sr.task_bound, w.depth(f));
  }
  StackWalk w(g);
  w.indirect = sr.hal_bound;
  w.firmware_indirect = std::max(sr.hal_bound, sr.task_bound);
  w.firmware_members = members;
  for (const std::string& f : entries) {
    const long d = w.depth(f);
    if (d > sr.entry_bound) {
      sr.entry_bound = d;
      sr.entry_from = g.label.at(f);
    }
  }
  if (!tick.empty()) sr.executive_bytes = g.frame.at(tick);
  sr.cycle = w.cycle;
  sr.unknown = w.unknown.size();
  return sr;
}

// ---- static memory (size) -------------------------------------------------------------------------------

struct LibrarySize {
  std::string name;
  long text = 0, data = 0, bss = 0;
  bool ok = false;
};

std::string run_capture(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

std::vector<LibrarySize> library_sizes() {
  std::vector<LibrarySize> v;
  std::stringstream list{std::string(LOCOPUSH_WCET_LIBRARIES)};
  std::string item;
  while (std::getline(list, item, ',')) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) continue;
    LibrarySize s;
    s.name = item.substr(0, eq);
    const std::string path = item.substr(eq + 1);
    const std::string out =
        run_capture(std::string(LOCOPUSH_WCET_SIZE_TOOL) + " -t '" + path + "' 2>/dev/null");
    std::stringstream lines(out);
    std::string line;
    while (std::getline(lines, line)) {
      if (line.find("(TOTALS)") == std::string::npos) continue;
      std::stringstream f(line);
      f >> s.text >> s.data >> s.bss;
      s.ok = !f.fail();
    }
    v.push_back(s);
  }
  return v;
}

// ---- instructions per task and per frame (callgrind, qemu trace) ---------------------------------------

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

/// The counted window: ticks from an MPC period's first frame, both solvers on the cap path.
/// per_tick[k][task]: the instructions of the task's run in the window's tick k (< 0: no run).
struct Counts {
  bool ran = false;
  std::string note;
  const char* method = nullptr;  ///< "callgrind" or "qemu-trace" when it ran
  double window_total = -1.0;    ///< qemu trace: every instruction in the window (< 0: not known)
  std::vector<std::array<double, kTaskCount>> per_tick;
  std::string driver_line;       ///< the driver's own account of its window
  int stage1_min_iterations = -1, stage2_min_iterations = -1;
  std::string stage1_iterations, stage2_iterations;
  /// The counted solves of one problem per stage at k = 0 and k = cap (kQpSymbols' order).
  std::array<double, 4> qp{-1.0, -1.0, -1.0, -1.0};
  double iteration_instructions(int stage) const {
    const double a = qp[static_cast<std::size_t>(2 * (stage - 1))], b = qp[static_cast<std::size_t>(2 * (stage - 1) + 1)];
    const int cap = stage == 1 ? loop::kStage1Cap : loop::kStage2Cap;
    return a >= 0.0 && b > a ? (b - a) / cap : -1.0;
  }
};

/// Reads the driver's "driver-iterations:" line (the iterations of every counted solve).
void parse_driver_log(const fs::path& log, Counts& c) {
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("driver: ", 0) == 0) c.driver_line = line.substr(8);
    if (line.rfind("driver-iterations:", 0) != 0) continue;
    std::stringstream f(line.substr(18));
    std::string word;
    int* target = nullptr;
    std::string* list = nullptr;
    while (f >> word) {
      if (word == "stage1") {
        target = &c.stage1_min_iterations;
        list = &c.stage1_iterations;
      } else if (word == "stage2") {
        target = &c.stage2_min_iterations;
        list = &c.stage2_iterations;
      } else if (target != nullptr) {
        const int n = std::atoi(word.c_str());
        *target = *target < 0 ? n : std::min(*target, n);
        *list += (list->empty() ? "" : " ") + word;
      }
    }
  }
}

/// Reads one callgrind dump (uncompressed names): inclusive Ir and calls per function.
[[maybe_unused]] void read_callgrind(const std::string& file, std::map<std::string, double>& inclusive,
                                     std::map<std::string, double>& calls, std::string& desc) {
  std::ifstream in(file);
  std::string line, fn, cfn;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line.rfind("desc:", 0) == 0) {
      desc += line;
    } else if (line.rfind("fn=", 0) == 0) {
      fn = line.substr(3);
    } else if (line.rfind("cfn=", 0) == 0) {
      cfn = line.substr(4);
    } else if (line.rfind("calls=", 0) == 0) {
      calls[cfn] += std::atof(line.c_str() + 6);
    } else if (std::isdigit(static_cast<unsigned char>(line[0])) || line[0] == '+' || line[0] == '-' ||
               line[0] == '*') {
      std::stringstream f(line);
      std::string pos;
      double ir = 0.0;
      f >> pos >> ir;
      if (!fn.empty()) inclusive[fn] += ir;  // self cost, or a call's inclusive cost
    }
  }
}

Counts callgrind_counts(const Options& o) {
  Counts c;
#if !defined(__x86_64__) || !LOCOPUSH_WCET_CALLGRIND
  c.note = "not counted: callgrind runs on the x86-64 host build only (this build is " LOCOPUSH_WCET_TARGET
           "); take the host report's counts for the same source";
  (void)o;
  return c;
#else
  if (!o.callgrind) {
    c.note = "not counted (--no-callgrind)";
    return c;
  }
  if (std::system("valgrind --version > /dev/null 2>&1") != 0) {
    c.note = "not counted: valgrind not found";
    return c;
  }
  const fs::path dir = fs::path(o.out) / "callgrind";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  const std::string cmd = "valgrind --tool=callgrind --instr-atstart=no --compress-strings=no "
                          "--compress-pos=no --callgrind-out-file='" + (dir / "cg.out").string() +
                          "' '" + self_exe() + "' --callgrind-driver > '" + (dir / "valgrind.log").string() +
                          "' 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    c.note = "not counted: the valgrind run failed (see callgrind/valgrind.log)";
    return c;
  }
  parse_driver_log(dir / "valgrind.log", c);
  // One dump per tick of the window, cg.out.1, cg.out.2, ... in order (cg.out: the exit dump).
  std::vector<std::pair<long, fs::path>> dumps;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("cg.out.", 0) == 0) dumps.emplace_back(std::atol(n.c_str() + 7), e.path());
  }
  std::sort(dumps.begin(), dumps.end());
  int mislabelled = 0;
  for (const auto& [index, d] : dumps) {
    std::map<std::string, double> incl, calls;
    std::string desc;
    read_callgrind(d.string(), incl, calls, desc);
    for (std::size_t q = 0; q < 4; ++q) {
      const auto i = incl.find(kQpSymbols[q]);
      const auto n = calls.find(kQpSymbols[q]);
      if (i != incl.end() && n != calls.end() && n->second > 0.0) c.qp[q] = i->second / n->second;
    }
    std::array<double, kTaskCount> row;
    row.fill(-1.0);
    bool any = false;
    for (int t = 0; t < kTaskCount; ++t) {
      const auto i = incl.find(kTaskFunctions[t].symbol);
      const auto n = calls.find(kTaskFunctions[t].symbol);
      if (i == incl.end() || n == calls.end() || n->second <= 0.0) continue;
      any = true;
      row[static_cast<std::size_t>(t)] = i->second / n->second;  // one call per tick
    }
    if (!any) continue;
    // The driver labels each dump with the tick's frame: check the order.
    const std::size_t at = desc.find("frame ");
    if (at != std::string::npos &&
        std::atoi(desc.c_str() + at + 6) != static_cast<int>(c.per_tick.size() % kFrames)) {
      ++mislabelled;
    }
    c.per_tick.push_back(row);
  }
  c.ran = !c.per_tick.empty() && mislabelled == 0;
  if (c.ran) c.method = "callgrind";
  c.note = c.ran ? "callgrind Ir (x86-64 host build): inclusive count of the tool's function of each task, one "
                   "dump per tick over " + std::to_string(c.per_tick.size()) +
                       " ticks from an MPC period's first frame with both solvers on the cap path while pushing"
                 : mislabelled ? "not counted: the callgrind dumps are not in tick order"
                               : "not counted: no task functions in the callgrind dumps";
  return c;
#endif
}

/// Instructions per task under qemu-user (the aarch64 build): this program runs itself again as
/// the count driver under a second qemu with the execution trace on (`-d in_asm,exec,nochain`),
/// the log going into a pipe that TraceCounter reads as it comes, so it never lands on a disk.
/// The emulator command is `--qemu CMD`, else $LOCOPUSH_WCET_QEMU, else
/// "qemu-aarch64 -L /usr/aarch64-linux-gnu". A guest's execve of a host program (the shell, the
/// host's qemu) runs it natively, so this works from inside the emulated report.
Counts trace_counts(const Options& o) {
  Counts c;
#if !defined(__aarch64__)
  c.note = "not counted: emulated run of a non-aarch64 build (the qemu trace counter drives qemu-aarch64)";
  (void)o;
  return c;
#else
  if (!o.callgrind) {
    c.note = "not counted (--no-callgrind)";
    return c;
  }
  std::string qemu = o.qemu;
  if (qemu.empty()) {
    const char* env = std::getenv("LOCOPUSH_WCET_QEMU");
    qemu = env != nullptr ? env : "";
  }
  if (qemu.empty()) qemu = "qemu-aarch64 -L /usr/aarch64-linux-gnu";
  if (std::system((qemu + " --version > /dev/null 2>&1").c_str()) != 0) {
    c.note = "not counted: the emulator command '" + qemu + "' does not run here (set it with --qemu CMD or "
             "LOCOPUSH_WCET_QEMU)";
    return c;
  }
  const fs::path dir = fs::path(o.out) / "qemu-trace";
  std::error_code ec;
  fs::create_directories(dir, ec);
  // Addresses without randomisation (setarch -R, when the host has it): libc's copies take
  // alignment-dependent paths, and the counts are then the same from run to run.
  const bool fixed_addresses = std::system("setarch -R true > /dev/null 2>&1") == 0;
  // The log on stdout (a pipe to this process); the driver writes to stderr only.
  const std::string cmd = std::string("exec ") + (fixed_addresses ? "setarch -R " : "") + qemu +
                          " -d in_asm,exec,nochain -D /dev/stdout '" + self_exe() +
                          "' --count-driver 2> '" + (dir / "driver.log").string() + "'";
  std::vector<std::string> symbols;
  for (const TaskFunction& t : kTaskFunctions) symbols.push_back(t.symbol);
  for (const char* q : kQpSymbols) symbols.push_back(q);
  wcet::TraceCounter counter(symbols, {kDispatchSymbol, "locopush_wcet_separator"}, "locopush_wcet_window_begin",
                             "locopush_wcet_window_end");
  const auto t0 = std::chrono::steady_clock::now();
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) {
    c.note = "not counted: could not start " + qemu;
    return c;
  }
  const int fd = fileno(p);
#ifdef F_SETPIPE_SZ
  fcntl(fd, F_SETPIPE_SZ, 1 << 20);  // fewer, larger reads (qemu writes a line at a time)
#endif
  std::vector<char> buf(1 << 20);
  for (;;) {
    const ssize_t n = read(fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    counter.feed(buf.data(), static_cast<std::size_t>(n));
    // A short read: let the pipe fill rather than wake up for every line.
    if (static_cast<std::size_t>(n) < buf.size() / 4) usleep(3000);
  }
  const int status = pclose(p);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    std::ofstream f(dir / "counts.txt");
    f << "command: " << cmd << "\nexit status: " << status << "\nseconds: " << seconds << "\nlog lines: "
      << counter.lines() << "\ntranslations: " << counter.translations() << "\nwindow opened: "
      << counter.window_opened() << ", closed: " << counter.window_closed() << "\nwindow instructions: "
      << counter.window_instructions() << "\nblocks run without a translation seen: "
      << counter.unknown_blocks() << "\n";
    for (int i = 0; i < kTaskCount; ++i) {
      f << kTaskFunctions[i].task << ": " << counter.runs(static_cast<std::size_t>(i)) << " runs:";
      for (std::uint64_t n : counter.run_counts(static_cast<std::size_t>(i))) f << " " << n;
      f << "\n";
    }
  }
  std::fprintf(stderr, "wcet_report: qemu trace count: %.1f s, %llu log lines\n", seconds,
               static_cast<unsigned long long>(counter.lines()));
  parse_driver_log(dir / "driver.log", c);
  if (status != 0 || !counter.window_opened() || !counter.window_closed()) {
    c.note = "not counted: the count driver under qemu's trace failed or did not push through its window (see "
             "qemu-trace/driver.log and counts.txt)";
    return c;
  }
  // Runs in order: a task of period P runs in the window's ticks 0, P, 2P, ... (from a period's
  // first frame).
  c.per_tick.assign(kTraceWindowTicks, {});
  for (auto& row : c.per_tick) row.fill(-1.0);
  bool complete = true;
  for (int t = 0; t < kTaskCount; ++t) {
    const auto& runs = counter.run_counts(static_cast<std::size_t>(t));
    const int period = kSchedule[static_cast<std::size_t>(t)].period_ticks;
    if (runs.size() != static_cast<std::size_t>(kTraceWindowTicks / period)) complete = false;
    for (std::size_t j = 0; j < runs.size() && static_cast<int>(j) * period < kTraceWindowTicks; ++j) {
      c.per_tick[j * static_cast<std::size_t>(period)][static_cast<std::size_t>(t)] = static_cast<double>(runs[j]);
    }
  }
  for (std::size_t q = 0; q < 4; ++q) {
    const auto& runs = counter.run_counts(kTaskCount + q);
    if (!runs.empty()) c.qp[q] = static_cast<double>(runs.front());
  }
  c.ran = complete;
  if (c.ran) {
    c.method = "qemu-trace";
    c.window_total = static_cast<double>(counter.window_instructions());
  }
  char note[1024];
  std::snprintf(note, sizeof note,
                "qemu TCG exec trace, aarch64 instructions: the count of each run (inclusive: the tool's function "
                "of the task and its callees) over a window of %d ticks from an MPC period's first frame with both "
                "solvers on the cap path while pushing, after a short setup (the head at the box, %.0f ms "
                "stand-up, %.0f ms balance, %.0f ms of pushing); %.0f instructions in the window in all, %.0f s%s",
                kTraceWindowTicks, kTraceStandUpUs * 1e-3, kTraceBalanceUs * 1e-3, kTracePushUs * 1e-3,
                static_cast<double>(counter.window_instructions()), seconds,
                fixed_addresses ? "" : "; address randomisation on (no setarch -R): counts may vary by ~0.1 %");
  c.note = c.ran ? note
                 : "not counted: the trace did not give every task one run per period of its window (inlined? see "
                   "qemu-trace/counts.txt)";
  return c;
#endif
}

/// The program under callgrind (`--callgrind-driver`) or under qemu's execution trace
/// (`--count-driver`): pushing, then a window of ticks with both solvers on the cap path, from
/// an MPC period's first frame. Under callgrind the setup (walk to the box, a second of pushing)
/// runs uninstrumented and the window dumps once per tick. Under the trace every instruction of
/// the setup goes through qemu's logger too, so the count driver reaches Push sooner: the head
/// starts at the box, stand-up takes 150 ms and balance 50 ms, and it pushes for 30 ms before its
/// window, between the window markers. Stage 2's cap-path solves are not released (they fail),
/// so their iterations come from a copy of the solver taken after each solve's first slice and
/// run to its end after the window.
int worst_case_driver(bool trace) {
  Episode e = kEpisodes[0];
  if (trace) e.gap_m = 0.0;
  sim::ClosedLoopConfig c = episode_config(e);
  c.plant.mocap.blackout_from_us = c.plant.mocap.blackout_until_us = -1;
  c.plant.yank.at_us = -1;
  c.plant.imu.nan_at_us = -1;
  c.firmware.supervisor.max_plan_fallbacks = 1000;  // the window's failed plans keep pushing
  c.firmware.supervisor.overrun_limit = 64;
  if (trace) {
    c.firmware.supervisor.stand_up_us = kTraceStandUpUs;
    c.firmware.supervisor.balance_settle_us = kTraceBalanceUs;
  }
  sim::ClosedLoop loop(c);
  auto& fw = loop.firmware();
  WcetProbe probe(ProbeMode::Plain);
  fw.set_probe(&probe);
  while (loop.now_us() < 12 * kSecond && fw.mode() != Mode::Push) loop.tick();
  loop.run_until(loop.now_us() + (trace ? kTracePushUs : kSecond));
  while (fw.ticks() % kPeriod != 0) loop.tick();
  loop::LogRow row;
  while (fw.log().pop(row)) {
  }
  const Mode before = fw.mode();
  const int window = trace ? kTraceWindowTicks : kCallgrindWindowTicks;
  std::vector<std::unique_ptr<Stage2Mpc>> replays;
  std::string its1;
#if LOCOPUSH_WCET_CALLGRIND
  if (!trace) {
    CALLGRIND_START_INSTRUMENTATION;
    CALLGRIND_ZERO_STATS;
  }
#endif
  if (trace) locopush_wcet_window_begin();
  for (int tick = 0; tick < window; ++tick) {
    fw.force_solver_iteration_cap(true);
    const loop::FirmwareCounters c0 = fw.counters();
    loop.tick();
#if LOCOPUSH_WCET_CALLGRIND
    if (!trace) {
      char label[32];
      std::snprintf(label, sizeof label, "frame %d", tick % kFrames);
      CALLGRIND_DUMP_STATS_AT(label);
    }
#endif
    const loop::FirmwareCounters& c1 = fw.counters();
    if (c1.stage1_solves + c1.stage1_failures != c0.stage1_solves + c0.stage1_failures) {
      its1 += " " + std::to_string(fw.contact_plan().qp.iterations);
    }
    if (tick % kPeriod == 0 && fw.stage2_mpc().in_progress()) replays.push_back(std::make_unique<Stage2Mpc>(fw.stage2_mpc()));
  }
  {
    // One iteration's instructions per stage: the last problems solved again at k = 0 and k = cap.
    const auto p1 = std::make_unique<Stage1Problem>(fw.stage1_optimizer().problem());
    const auto p2 = std::make_unique<Stage2Problem>(fw.stage2_mpc().problem());
    auto ws1 = std::make_unique<control::Stage1Qp::Workspace>();
    auto ws2 = std::make_unique<control::Stage2Qp::Workspace>();
    ws1->set_cap_path(true);
    ws2->set_cap_path(true);
    loop::FlushToZeroScope ftz;
    locopush_wcet_separator();
    locopush_wcet_qp_stage1_k0(p1.get(), ws1.get());
    locopush_wcet_separator();
    locopush_wcet_qp_stage1_kcap(p1.get(), ws1.get());
    locopush_wcet_separator();
    locopush_wcet_qp_stage2_k0(p2.get(), ws2.get());
    locopush_wcet_separator();
    locopush_wcet_qp_stage2_kcap(p2.get(), ws2.get());
    locopush_wcet_separator();
#if LOCOPUSH_WCET_CALLGRIND
    if (!trace) CALLGRIND_DUMP_STATS_AT("qp");
#endif
  }
  if (trace) locopush_wcet_window_end();
#if LOCOPUSH_WCET_CALLGRIND
  if (!trace) CALLGRIND_STOP_INSTRUMENTATION;
#endif
  std::string its2;
  int at_cap2 = 0;
  for (auto& r : replays) {
    const mpc::QpResult q = replay_stage2(*r);
    its2 += " " + std::to_string(q.iterations);
    if (q.iterations == loop::kStage2Cap) ++at_cap2;
  }
  // stderr: under the trace, stdout may be the log.
  std::fprintf(stderr, "driver: %.3f s simulated before the window of %d ticks, mode %s before and %s after it; "
               "iterations of stage 1:%s, of stage 2:%s (%d of %zu at the cap)\n",
               static_cast<double>(loop.now_us() - window * loop::kTickUs) * 1e-6, window, loop::to_string(before),
               loop::to_string(fw.mode()), its1.c_str(), its2.c_str(), at_cap2, replays.size());
  std::fprintf(stderr, "driver-iterations: stage1%s stage2%s\n", its1.c_str(), its2.c_str());
  // A driver that did not push says so (the counts would not be the cap path's while pushing).
  return before == Mode::Push && fw.mode() == Mode::Push ? 0 : 3;
}

// ---- platform ---------------------------------------------------------------------------------------

std::string read_first(const char* path) {
  std::ifstream in(path);
  std::string s;
  std::getline(in, s);
  return s;
}

/// The machine's steal time so far [s] (/proc/stat: time the hypervisor ran other guests).
double steal_seconds() {
  std::stringstream f(read_first("/proc/stat"));
  std::string cpu;
  double v[8] = {};
  f >> cpu;
  for (double& x : v) f >> x;
  return f.fail() ? NAN : v[7] / static_cast<double>(sysconf(_SC_CLK_TCK));
}

struct Platform {
  std::string machine, kernel, cpu, clocksource;
  bool hypervisor = false, preempt_rt = false, emulated = false;
  std::string compiler;
  std::string summary() const {
    std::string s = cpu.empty() ? machine : cpu;
    s += ", " + machine + ", Linux " + kernel;
    if (emulated) s += ", emulated (qemu-user)";
    if (hypervisor) s += ", virtual machine";
    s += preempt_rt ? ", PREEMPT_RT" : ", not PREEMPT_RT";
    return s;
  }
};

Platform platform(bool force_emulated) {
  Platform p;
  utsname u{};
  if (uname(&u) == 0) {
    p.machine = u.machine;
    p.kernel = std::string(u.release) + " " + u.version;
  }
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  bool x86_fields = false;
  while (std::getline(in, line)) {
    if (p.cpu.empty() && line.rfind("model name", 0) == 0) p.cpu = line.substr(line.find(':') + 2);
    if (line.rfind("vendor_id", 0) == 0) x86_fields = true;
    if (line.rfind("flags", 0) == 0 && line.find(" hypervisor") != std::string::npos) p.hypervisor = true;
  }
  p.clocksource = read_first("/sys/devices/system/clocksource/clocksource0/current_clocksource");
  p.preempt_rt = read_first("/sys/kernel/realtime") == "1" || p.kernel.find("PREEMPT_RT") != std::string::npos;
#if defined(__aarch64__)
  p.emulated = force_emulated || x86_fields;  // an x86 /proc/cpuinfo under an arm64 program
#else
  p.emulated = force_emulated;
  (void)x86_fields;
#endif
  p.compiler = "GCC " __VERSION__;
  return p;
}

// ---- output -----------------------------------------------------------------------------------------

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      o += ' ';
    } else {
      o += c;
    }
  }
  return o;
}

std::string num(double v, int digits = 3) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string count_or_null(double v) { return v >= 0.0 ? num(v, 0) : "null"; }
std::string count_or_dash(double v) { return v >= 0.0 ? num(v, 0) : "-"; }

std::string stats_json(const Stats& s) {
  return "\"samples\": " + std::to_string(s.samples) + ", \"min_us\": " + num(s.min_us) + ", \"median_us\": " +
         num(s.median_us) + ", \"p99_us\": " + num(s.p99_us) + ", \"p999_us\": " + num(s.p999_us) +
         ", \"max_us\": " + num(s.max_us) + ", \"mean_us\": " + num(s.mean_us);
}

struct FrameTask {
  int task = 0;
  std::uint32_t budget_us = 0;
  double max_us = 0.0, bound_us = 0.0, instructions = -1.0;
};

struct Frame {
  int index = 0;
  double frame_us = loop::kTickUs;
  double limit_us = loop::kFrameLimitUs;
  std::uint32_t budget_us = 0;
  double sum_max_us = 0.0, sum_bound_us = 0.0;
  double solver_bound_us = 0.0;  ///< the solver rows' part of sum_bound_us
  double sum_bound_one_pass_us = 0.0;  ///< the same with the 1 kHz rows at the first pass's pWCET (for comparison)
  double fast_p999_us = 0.0;     ///< the 1 kHz rows' undisturbed p99.9, summed (for scale beside their pWCETs)
  double max_tick_us = 0.0, p999_tick_us = 0.0;  ///< the real ticks of this frame (sum of their tasks)
  std::size_t ticks = 0;
  double max_tick_clean_us = 0.0, p999_tick_clean_us = 0.0;  ///< of those the thread ran through
  std::size_t clean_ticks = 0;
  double instructions = -1.0;  ///< sum of the tasks' largest counts in this frame (< 0: not all known)
  std::vector<FrameTask> tasks;
  std::string names() const {
    std::string s;
    for (const FrameTask& t : tasks) s += std::string(s.empty() ? "" : " + ") + kSchedule[t.task].name;
    return s;
  }
};

void write_histograms(const fs::path& file, const std::vector<TaskReport>& tasks, const RunRecord& r) {
  std::ofstream j(file);
  j << "{\"tasks\": [\n";
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const TaskReport& t = tasks[i];
    const std::vector<double>& x = r.task[static_cast<int>(t.spec->id)].us;
    // Log-spaced bins: the body (around a microsecond) and the tail (milliseconds) both show.
    const int bins = 120;
    const double lo = std::max(t.all.min_us, 0.01), hi = std::max(t.all.max_us, lo * 1.01);
    const double step = std::log(hi / lo) / bins;
    std::vector<std::uint64_t> counts(bins, 0);
    for (double v : x) {
      const int b = v <= lo ? 0 : static_cast<int>(std::log(v / lo) / step);
      counts[static_cast<std::size_t>(std::clamp(b, 0, bins - 1))]++;
    }
    j << "  {\"name\": \"" << t.spec->name << "\", \"budget_us\": " << t.spec->budget_us
      << ", \"max_us\": " << num(t.all.max_us) << ", \"p999_us\": " << num(t.all.p999_us)
      << ", \"median_us\": " << num(t.all.median_us) << ", \"pwcet_us\": " << num(t.pwcet_us)
      << ", \"edges_us\": [";
    for (int b = 0; b <= bins; ++b) j << (b ? "," : "") << num(lo * std::exp(step * b), 4);
    j << "], \"counts\": [";
    for (int b = 0; b < bins; ++b) j << (b ? "," : "") << counts[static_cast<std::size_t>(b)];
    j << "]}" << (i + 1 < tasks.size() ? "," : "") << "\n";
  }
  j << "]}\n";
}

/// The worst frame's instructions on a machine of `ipus` instructions per microsecond, and the
/// slowest such machine on which the schedule still fits.
struct MachineFit {
  bool known = false;
  int worst_frame = -1;
  double worst_frame_instructions = 0.0;
  double worst_frame_us = 0.0;          ///< at ipus
  double worst_frame_load = 0.0;        ///< of the 1 ms tick
  double min_ipus_budgets = 0.0;        ///< every task within its frame's budget
  std::string min_ipus_budgets_at;      ///< the task and frame that decide it
  double min_ipus_frame_limit = 0.0;    ///< every frame within kFrameLimitUs
  double min_ipus_tick = 0.0;           ///< every frame within the tick
  double period_instructions = 0.0;     ///< the MPC period's frames together
  double period_us = 0.0;               ///< at ipus
  double min_ipus_period = 0.0;         ///< the period within its frames' limits (a lower-priority 3 ms task)
  std::string option;                   ///< what the schedule needs on that machine
};

MachineFit fit_on(const std::vector<Frame>& frames, double ipus) {
  MachineFit m;
  m.known = true;
  for (const Frame& f : frames) {
    if (f.instructions < 0.0) {
      m.known = false;
      continue;
    }
    if (f.instructions > m.worst_frame_instructions) {
      m.worst_frame_instructions = f.instructions;
      m.worst_frame = f.index;
    }
    for (const FrameTask& t : f.tasks) {
      const double need = t.instructions / t.budget_us;
      if (need > m.min_ipus_budgets) {
        m.min_ipus_budgets = need;
        m.min_ipus_budgets_at = std::string(kSchedule[t.task].name) + " in frame " + std::to_string(f.index);
      }
    }
  }
  m.worst_frame_us = m.worst_frame_instructions / ipus;
  m.worst_frame_load = m.worst_frame_us / loop::kTickUs;
  m.min_ipus_frame_limit = m.worst_frame_instructions / loop::kFrameLimitUs;
  m.min_ipus_tick = m.worst_frame_instructions / loop::kTickUs;
  for (const Frame& f : frames) m.period_instructions += std::max(0.0, f.instructions);
  m.period_us = m.period_instructions / ipus;
  m.min_ipus_period = m.period_instructions / (static_cast<double>(kFrames) * loop::kFrameLimitUs);
  m.option = ipus >= m.min_ipus_budgets ? "the sliced table as it is (every task within its frame's budget)"
             : ipus >= m.min_ipus_frame_limit
                 ? "the sliced table with budgets and slices retuned for it (every frame fits the limit, not every "
                   "budget)"
             : ipus >= m.min_ipus_period
                 ? "the MPC stages as a lower-priority 3 ms task (the period fits, a frame does not)"
                 : "neither: the MPC period's work does not fit its 3 ms (fewer iterations, a shorter horizon or a "
                   "faster computer)";
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    usage();
    return 2;
  }
  for (int i = 0; i < kTaskCount; ++i) {
    if (std::strcmp(kSchedule[static_cast<std::size_t>(i)].name, kTaskFunctions[i].task) != 0) {
      std::fprintf(stderr, "wcet_report: the tool's task functions are out of date: row %d is %s, the tool has %s\n",
                   i, kSchedule[static_cast<std::size_t>(i)].name, kTaskFunctions[i].task);
      return 2;
    }
  }
  if (o.driver || o.count_driver) return worst_case_driver(o.count_driver);
  if (o.cycles == 0) o.cycles = o.quick ? 24000 : 240000;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    std::fprintf(stderr, "wcet_report: cannot create %s: %s\n", o.out.c_str(), ec.message().c_str());
    return 2;
  }
  const Platform plat = platform(o.emulated);
  const std::string load_before = read_first("/proc/loadavg");
  const double steal0 = steal_seconds();
  const auto wall0 = std::chrono::steady_clock::now();
  const ProbeMode main_mode = o.no_ftz ? ProbeMode::FtzOff : ProbeMode::Plain;

  // ---- the run (and, with --ftz-compare, the same episodes without flush-to-zero, interleaved) ----
  auto rec = std::make_unique<RunRecord>();
  std::unique_ptr<RunRecord> cmp = o.ftz_compare ? std::make_unique<RunRecord>() : nullptr;
  // The repeat passes: the same episodes timed again, each right after the first pass's, for the
  // 1 kHz rows' bounds (repeat_floor).
  std::vector<std::unique_ptr<RunRecord>> again;
  for (int p = 1; p < o.passes; ++p) {
    again.push_back(std::make_unique<RunRecord>());
    again.back()->repeat = true;
  }
  // Problems re-solved for the solver bound: 120 for the default run, fewer for short runs
  // (each costs 31 x repeats solves; under qemu that is what takes the time).
  const std::size_t problems = o.quick ? 12 : static_cast<std::size_t>(std::clamp(o.cycles / 2000L, 12L, 120L));
  rec->problems1.capacity = problems;
  rec->problems2.capacity = problems;
  rec->bursts1.capacity = problems;
  long left = o.cycles;
  for (int e = 0; left > 0; e = (e + 1) % kEpisodeCount) {
    const long n = std::min<long>(left, kEpisodes[e].duration_us / loop::kTickUs);
    const std::size_t before = rec->tick_us.size();
    run_episode(kEpisodes[e], n, *rec, main_mode);
    const long ran = static_cast<long>(rec->tick_us.size() - before);
    if (cmp) run_episode(kEpisodes[e], ran, *cmp, ProbeMode::FtzOff);
    for (auto& a : again) run_episode(kEpisodes[e], ran, *a, main_mode);
    left -= ran;
    std::fprintf(stderr, "wcet_report: %s\n", rec->episode_lines.back().c_str());
  }
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const std::string load_after = read_first("/proc/loadavg");
  const double steal_s = steal_seconds() - steal0;
  const long instrumented_ticks = std::min(o.cycles, kInstrumentedTicks);
  const Instrumented inst = run_instrumented(instrumented_ticks);
  std::fprintf(stderr, "wcet_report: instrumented pass (stack paint, underflow flags): %ld ticks\n", inst.ticks);

  // ---- statistics ----
  std::vector<TaskReport> tasks;
  for (const loop::TaskSpec& t : kSchedule) tasks.push_back(summarise(t, rec->task[static_cast<int>(t.id)]));
  std::vector<TaskReport> clean;  // the ticks the thread ran through (bounds, targets)
  for (const loop::TaskSpec& t : kSchedule) clean.push_back(summarise(t, clean_of(rec->task[static_cast<int>(t.id)])));
  std::vector<const RunRecord*> passes{rec.get()};
  for (const auto& a : again) {
    const std::string why = passes_differ(*rec, *a);
    if (!why.empty()) {
      std::fprintf(stderr, "wcet_report: pass %zu ran differently from the first (%s): the run is not deterministic\n",
                   passes.size() + 1, why.c_str());
      return 1;
    }
    passes.push_back(a.get());
  }
  std::vector<TaskReport> floors;  // the repeat floor of the undisturbed runs (the 1 kHz rows' bounds)
  for (const loop::TaskSpec& t : kSchedule) floors.push_back(summarise(t, clean_of(repeat_floor(passes, static_cast<int>(t.id)))));
  std::vector<TaskReport> tasks_cmp;
  if (cmp) {
    for (const loop::TaskSpec& t : kSchedule) tasks_cmp.push_back(summarise(t, cmp->task[static_cast<int>(t.id)]));
  }
  for (int i = 0; i < kTaskCount; ++i) {
    tasks[static_cast<std::size_t>(i)].stack_bytes = inst.stack_bytes[static_cast<std::size_t>(i)];
    tasks[static_cast<std::size_t>(i)].stack_saturated = inst.saturated[static_cast<std::size_t>(i)];
    tasks[static_cast<std::size_t>(i)].instrumented_runs = inst.runs[static_cast<std::size_t>(i)];
    tasks[static_cast<std::size_t>(i)].underflow_runs = inst.underflow_runs[static_cast<std::size_t>(i)];
  }

  // ---- the solvers ----
  const int repeats = o.quick ? 3 : 5;
  SolverReport s1, s2;
  s1.stage = 1;
  s1.task = kSchedule[kStage1].name;
  s1.cap = loop::kStage1Cap;
  s1.schedule_iteration_us = loop::kStage1IterationUs;
  s1.schedule_setup_us = loop::kStage1SetupUs;
  s2.stage = 2;
  s2.task = kSchedule[kStage2].name;
  s2.cap = loop::kStage2Cap;
  s2.schedule_iteration_us = loop::kStage2IterationUs;
  s2.schedule_setup_us = loop::kStage2SetupUs;
  s1.sweep = sweep_solver<control::Stage1Qp>(rec->problems1.items, s1.cap, repeats);
  s2.sweep = sweep_solver<control::Stage2Qp>(rec->problems2.items, s2.cap, repeats);
  {
    // Stage 1's set-up: each cap-path solve's task time less its QP iterations, T(cap) - T(0)
    // of the same problem re-solved (the fastest of `repeats`).
    loop::FlushToZeroScope ftz;
    auto ws = std::make_unique<control::Stage1Qp::Workspace>();
    ws->set_cap_path(true);
    std::vector<double> setup;
    for (const Stage1Burst& b : rec->bursts1.items) {
      const double all = cap_path_solve_us<control::Stage1Qp>(b.problem, *ws, repeats);
      double none = 1e300;
      for (int r = 0; r < repeats; ++r) {
        mpc::QpOptions opt;
        opt.warm_start = mpc::WarmStart::Cold;
        opt.max_iterations = 0;
        const auto t0 = std::chrono::steady_clock::now();
        control::Stage1Qp::solve(b.problem, *ws, opt);
        none = std::min(none, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      }
      setup.push_back(b.task_us - (all - none));
    }
    s1.setup_samples = setup.size();
    s1.setup_p99_us = quantile_of(setup, 0.99);
    s1.setup_median_us = quantile_of(setup, 0.5);
  }
  s1.finish_median_us = s1.finish_p99_us = 0.0;  // stage 1 runs whole: its end is in its set-up figure
  s2.setup_samples = rec->stage2_setup_us.size();
  s2.setup_p99_us = quantile_of(rec->stage2_setup_us, 0.99);
  s2.setup_median_us = quantile_of(rec->stage2_setup_us, 0.5);
  s2.finish_p99_us = quantile_of(rec->stage2_finish_us, 0.99);
  s2.finish_median_us = quantile_of(rec->stage2_finish_us, 0.5);
  s1.forced_solves = rec->stage1_forced;
  s1.forced_at_cap = rec->stage1_forced_at_cap;
  s1.cap_path_iterations = rec->stage1_forced > 0 ? rec->stage1_forced_min_iterations : -1;
  s2.forced_solves = rec->stage2_forced;
  s2.forced_at_cap = rec->stage2_forced_at_cap;
  s2.cap_path_iterations = rec->stage2_forced > 0 ? rec->stage2_forced_min_iterations : -1;

  // ---- stack, memory ----
  const StackReport stack = stack_bound(LOCOPUSH_WCET_BUILD_DIR);
  const std::vector<LibrarySize> libs = library_sizes();
  long lib_data = 0, lib_bss = 0, lib_text = 0;
  for (const LibrarySize& l : libs) {
    lib_text += l.text;
    lib_data += l.data;
    lib_bss += l.bss;
  }
  const long firmware_object = static_cast<long>(sizeof(loop::DefaultFirmware));
  const long static_memory = lib_data + lib_bss + firmware_object;

  // ---- instructions ----
  const Counts cg = plat.emulated ? trace_counts(o) : callgrind_counts(o);
  if (cg.ran) {
    for (std::size_t k = 0; k < cg.per_tick.size(); ++k) {
      const std::size_t f = k % kFrames;
      for (int t = 0; t < kTaskCount; ++t) {
        const double n = cg.per_tick[k][static_cast<std::size_t>(t)];
        if (n < 0.0) continue;
        TaskReport& r = tasks[static_cast<std::size_t>(t)];
        r.instructions = std::max(r.instructions, n);
        r.instructions_frame[f] = std::max(r.instructions_frame[f], n);
      }
    }
    // A whole cap-path solve: stage 1's run; stage 2's three slices of one period.
    s1.cap_path_instructions = tasks[kStage1].instructions;
    for (std::size_t p = 0; (p + 1) * kPeriod <= cg.per_tick.size(); ++p) {
      double sum = 0.0;
      for (int f = 0; f < kPeriod; ++f) sum += cg.per_tick[p * kPeriod + static_cast<std::size_t>(f)][kStage2];
      s2.cap_path_instructions = std::max(s2.cap_path_instructions, sum);
    }
    // The counted window's solves ran on the cap path too: their iterations count.
    if (cg.stage1_min_iterations >= 0) s1.cap_path_iterations = std::min(s1.cap_path_iterations, cg.stage1_min_iterations);
    if (cg.stage2_min_iterations >= 0) s2.cap_path_iterations = std::min(s2.cap_path_iterations, cg.stage2_min_iterations);
    s1.counted_iterations = cg.stage1_iterations;
    s2.counted_iterations = cg.stage2_iterations;
  }

  // ---- the solvers' set-up and bound ----
  // With instruction counts: one iteration's count (stage 1: its problem solved at k = cap and
  // k = 0 in the driver; stage 2: the middle slice of each counted period, its
  // kStage2SliceIterations[1] whole iterations),
  // the set-up's (the first frame's run less its iterations) and the end's (stage 2's last slice
  // less its iterations), timed at the worst iteration's rate. Without counts: the in-situ p99.
  if (cg.ran) {
    const double i1 = cg.iteration_instructions(1);
    if (i1 > 0.0 && tasks[kStage1].instructions >= 0.0) {
      s1.iteration_instructions = i1;
      s1.setup_instructions = tasks[kStage1].instructions - s1.cap * i1;
      s1.finish_instructions = 0.0;
    }
    const int n0 = loop::kStage2SliceIterations[0], n1 = loop::kStage2SliceIterations[1],
              n2 = loop::kStage2SliceIterations[kPeriod - 1];
    double its = 0.0;
    int periods = 0;
    for (std::size_t p = 0; (p + 1) * kPeriod <= cg.per_tick.size(); ++p) {
      const double a = cg.per_tick[p * kPeriod][kStage2], b = cg.per_tick[p * kPeriod + 1][kStage2],
                   c = cg.per_tick[p * kPeriod + kPeriod - 1][kStage2];
      if (a < 0.0 || b <= 0.0 || c < 0.0) continue;
      const double i = b / n1;
      its += i;
      ++periods;
      s2.setup_instructions = std::max(s2.setup_instructions, a - n0 * i);
      s2.finish_instructions = std::max(s2.finish_instructions, c - n2 * i);
    }
    if (periods > 0) s2.iteration_instructions = its / periods;
  }
  for (SolverReport* s : {&s1, &s2}) {
    // The larger of the counted instructions at the worst iteration's rate and the in-situ median
    // (the set-up's own rate differs from an iteration's: cold data, other code); the in-situ p99
    // only where nothing was counted.
    if (s->iteration_instructions > 0.0 && s->setup_instructions >= 0.0 && s->sweep.per_iteration_us > 0.0) {
      const double us_per_instruction = s->sweep.per_iteration_us / s->iteration_instructions;
      s->setup_from_instructions_us = s->setup_instructions * us_per_instruction;
      s->finish_from_instructions_us = std::max(0.0, s->finish_instructions) * us_per_instruction;
      s->setup_us = std::max(s->setup_from_instructions_us, std::isfinite(s->setup_median_us) ? s->setup_median_us : 0.0);
      s->finish_us = std::max(s->finish_from_instructions_us, std::isfinite(s->finish_median_us) ? s->finish_median_us : 0.0);
      s->setup_method = "the larger of the counted instructions at the worst iteration's rate and the in-situ median";
    } else {
      s->setup_us = s->setup_p99_us;
      s->finish_us = std::isfinite(s->finish_p99_us) ? std::max(0.0, s->finish_p99_us) : 0.0;
      s->setup_method = "in situ, 99th percentile over the undisturbed cap-path solves";
    }
    s->bound_us = s->setup_us + s->finish_us + s->cap * s->sweep.per_iteration_us;
    s->iteration_within_schedule = s->sweep.per_iteration_us <= s->schedule_iteration_us;
    s->setup_within_schedule = s->setup_us <= s->schedule_setup_us;
  }

  // ---- per-frame bounds and the frames ----
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    TaskReport& t = tasks[i];
    for (int f = 0; f < kFrames; ++f) {
      double b = floors[i].pwcet_us;  // the 1 kHz tasks: the pWCET of their repeat floor
      if (t.spec->id == TaskId::Stage1) b = s1.bound_us;
      if (t.spec->id == TaskId::Stage2) {
        b = loop::kStage2SliceIterations[static_cast<std::size_t>(f % kPeriod)] * s2.sweep.per_iteration_us +
            (f % kPeriod == 0 ? s2.setup_us : 0.0) + (f % kPeriod == kPeriod - 1 ? s2.finish_us : 0.0);
      }
      t.bound_us[static_cast<std::size_t>(f)] = t.runs_in[static_cast<std::size_t>(f)] ? b : 0.0;
    }
  }
  std::vector<Frame> frames;
  for (int f = 0; f < kFrames; ++f) {
    Frame fr;
    fr.index = f;
    fr.budget_us = loop::frame_budget_us(static_cast<std::uint32_t>(f));
    bool all_counted = true;
    for (const TaskReport& t : tasks) {
      if (!t.runs_in[static_cast<std::size_t>(f)]) continue;
      FrameTask ft;
      ft.task = static_cast<int>(t.spec->id);
      ft.budget_us = loop::task_budget_us(*t.spec, static_cast<std::uint32_t>(f));
      ft.max_us = t.frame[static_cast<std::size_t>(f)].max_us;
      ft.bound_us = t.bound_us[static_cast<std::size_t>(f)];
      ft.instructions = t.instructions_frame[static_cast<std::size_t>(f)];
      all_counted = all_counted && ft.instructions >= 0.0;
      fr.sum_max_us += ft.max_us;
      fr.sum_bound_us += ft.bound_us;
      fr.sum_bound_one_pass_us += is_solver(*t.spec) ? ft.bound_us : clean[static_cast<std::size_t>(ft.task)].pwcet_us;
      if (is_solver(*t.spec)) fr.solver_bound_us += ft.bound_us;
      else fr.fast_p999_us += clean[static_cast<std::size_t>(ft.task)].frame[static_cast<std::size_t>(f)].p999_us;
      fr.tasks.push_back(ft);
    }
    if (all_counted) {
      fr.instructions = 0.0;
      for (const FrameTask& t : fr.tasks) fr.instructions += t.instructions;
    }
    std::vector<double> ticks, clean_ticks;
    for (std::size_t k = 0; k < rec->tick_us.size(); ++k) {
      if (rec->tick_frame[k] != f) continue;
      ticks.push_back(rec->tick_us[k]);
      if (!rec->tick_switched[k]) clean_ticks.push_back(rec->tick_us[k]);
    }
    const Stats ts = stats_of(ticks), cs = stats_of(clean_ticks);
    fr.ticks = ts.samples;
    fr.max_tick_us = ts.max_us;
    fr.p999_tick_us = ts.p999_us;
    fr.clean_ticks = cs.samples;
    fr.max_tick_clean_us = cs.max_us;
    fr.p999_tick_clean_us = cs.p999_us;
    frames.push_back(fr);
  }
  double worst_bound = 0.0, worst_bound_one_pass = 0.0, worst_tick = 0.0, worst_clean_tick = 0.0;
  for (const Frame& f : frames) {
    worst_bound = std::max(worst_bound, f.sum_bound_us);
    worst_bound_one_pass = std::max(worst_bound_one_pass, f.sum_bound_one_pass_us);
    worst_tick = std::max(worst_tick, f.max_tick_us);
    worst_clean_tick = std::max(worst_clean_tick, f.max_tick_clean_us);
  }
  const int fast_rows = static_cast<int>(std::count_if(kSchedule.begin(), kSchedule.end(), is_fast));
  const std::uint64_t late_fast_tasks = rec->lateness.late_by_solver_frames * static_cast<std::uint64_t>(fast_rows);
  const std::uint64_t late_fast_tasks_clean = rec->lateness_clean.late_by_solver_frames * static_cast<std::uint64_t>(fast_rows);
  const double target_us = 0.7 * loop::kTickUs;
  const bool emulated_times = plat.emulated;
  // Every pass's own figures, and its largest undisturbed tick as the other passes measured the
  // same tick (the same work: what one pass alone took longer over came from outside the firmware).
  struct PassFigures {
    std::uint64_t disturbed = 0, late_fast = 0, late_fast_clean = 0;
    double max_tick_us = 0.0, max_tick_clean_us = 0.0;
    std::size_t max_tick_clean_at = 0;
    std::vector<double> same_tick_elsewhere_us;  ///< that tick in the other passes, in pass order
  };
  std::vector<PassFigures> pass_figures;
  for (const RunRecord* p : passes) {
    PassFigures f;
    f.disturbed = p->switched_ticks;
    f.late_fast = p->lateness.late_by_solver_frames * static_cast<std::uint64_t>(fast_rows);
    f.late_fast_clean = p->lateness_clean.late_by_solver_frames * static_cast<std::uint64_t>(fast_rows);
    for (std::size_t k = 0; k < p->tick_us.size(); ++k) {
      f.max_tick_us = std::max(f.max_tick_us, p->tick_us[k]);
      if (!p->tick_switched[k] && p->tick_us[k] > f.max_tick_clean_us) {
        f.max_tick_clean_us = p->tick_us[k];
        f.max_tick_clean_at = k;
      }
    }
    for (const RunRecord* q : passes) {
      if (q != p) f.same_tick_elsewhere_us.push_back(q->tick_us[f.max_tick_clean_at]);
    }
    pass_figures.push_back(f);
  }
  // The repeat floor of the ticks: at every tick the least undisturbed total over the passes (a
  // tick one pass really measured), and the robot's timeline (late frames) over those ticks.
  struct FloorTicks {
    std::size_t ticks = 0, disturbed_in_every_pass = 0;
    double max_tick_us = 0.0;
    Lateness lateness;
  } floor_ticks;
  {
    for (std::size_t k = 0; k < rec->tick_us.size(); ++k) {
      if (rec->tick_first[k]) floor_ticks.lateness.restart();
      const RunRecord* best = nullptr;
      for (const RunRecord* p : passes) {
        if (!p->tick_switched[k] && (best == nullptr || p->tick_us[k] < best->tick_us[k])) best = p;
      }
      if (best == nullptr) {  // as in each pass's own timeline: a disturbed tick starts it anew
        ++floor_ticks.disturbed_in_every_pass;
        floor_ticks.lateness.restart();
        continue;
      }
      ++floor_ticks.ticks;
      floor_ticks.max_tick_us = std::max(floor_ticks.max_tick_us, best->tick_us[k]);
      floor_ticks.lateness.frame(best->tick_us[k], best->tick_fast_us[k]);
    }
  }
  const std::uint64_t late_fast_tasks_floor = floor_ticks.lateness.late_by_solver_frames * static_cast<std::uint64_t>(fast_rows);
  const MachineFit robot = cg.ran ? fit_on(frames, o.robot_ipus) : MachineFit{};
  // This host's own rate on the solver's iterations, for scale: stage 2's middle slice.
  const double host_ipus = s2.iteration_instructions > 0.0 && s2.sweep.median_iteration_us > 0.0
                               ? s2.iteration_instructions / s2.sweep.median_iteration_us
                               : NAN;

  // ---- write ----
  const fs::path dir(o.out);
  write_histograms(dir / "wcet-histograms.json", tasks, *rec);
  const std::string clock = "CLOCK_MONOTONIC (clock_gettime) around each task in Firmware::tick, ns; kernel "
                            "clocksource " + plat.clocksource;
  const std::string method =
      "measurement: " + std::to_string(o.cycles) + " ticks of the whole firmware in the simulated closed loop (" +
      std::to_string(rec->episodes) + " episodes), through the firmware's TaskProbe (one function of the tool per "
      "task), one MPC period with both solvers on their cap path every " + std::to_string(kBurstPeriodTicks) +
      " ticks, flush-to-zero " + (o.no_ftz ? "off (--no-ftz)" : "on as on the robot") +
      "; " + std::to_string(passes.size()) + " timed passes of the same episodes (the figures are the first pass's; "
      "a 1 kHz task's bound is the pWCET of its repeat floor, run by run the least time over the passes)"
      "; pWCET: Gumbel fit (maximum likelihood) to block maxima, per-run exceedance " + num(kExceedance, 12) +
      "; solver bound: set-up (p99 over the cap-path solves) + cap x worst measured iteration (re-solved "
      "closed-loop problems); stack: measured paint per task (instrumented pass) and the static bound of the "
      "executive's entry (GCC call graphs); instructions: " +
      (plat.emulated ? "qemu exec trace (aarch64)" : "callgrind (x86-64)");
  const std::string ftz_state = o.no_ftz ? "off" : "on";

  {
    std::ofstream j(dir / "wcet-report.json");
    j << "{\n";
    j << "  \"platform\": \"" << json_escape(plat.summary()) << "\",\n";
    j << "  \"platform_detail\": {\"machine\": \"" << json_escape(plat.machine) << "\", \"cpu\": \""
      << json_escape(plat.cpu) << "\", \"kernel\": \"" << json_escape(plat.kernel) << "\", \"virtual_machine\": "
      << (plat.hypervisor ? "true" : "false") << ", \"preempt_rt\": " << (plat.preempt_rt ? "true" : "false")
      << ", \"emulated\": " << (plat.emulated ? "true" : "false") << ", \"build\": \"" << LOCOPUSH_WCET_TARGET
      << "\", \"compiler\": \"" << json_escape(plat.compiler) << "\", \"cpus_online\": "
      << sysconf(_SC_NPROCESSORS_ONLN) << "},\n";
    j << "  \"method\": \"" << json_escape(method) << "\",\n";
    j << "  \"clock_source\": \"" << json_escape(clock) << "\",\n";
    j << "  \"timings_emulated\": " << (plat.emulated ? "true" : "false") << ",\n";
    j << "  \"flush_to_zero\": " << (o.no_ftz ? "false" : "true") << ",\n";
    j << "  \"cycles\": " << o.cycles << ",\n";
    j << "  \"episodes\": " << rec->episodes << ",\n";
    j << "  \"exceedance_probability\": " << num(kExceedance, 12) << ",\n";
    j << "  \"schedule\": {\"tick_us\": " << loop::kTickUs << ", \"frame_limit_us\": " << loop::kFrameLimitUs
      << ", \"mpc_period_ticks\": " << kPeriod << ", \"hyperperiod_ticks\": " << kFrames
      << ", \"stage2_slice_iterations\": [";
    for (int f = 0; f < kPeriod; ++f) j << (f ? ", " : "") << loop::kStage2SliceIterations[static_cast<std::size_t>(f)];
    j << "], \"stage1_setup_us\": " << loop::kStage1SetupUs << ", \"stage1_iteration_us\": " << loop::kStage1IterationUs
      << ", \"stage2_setup_us\": " << loop::kStage2SetupUs << ", \"stage2_iteration_us\": " << loop::kStage2IterationUs
      << "},\n";
    j << "  \"tasks\": [\n";
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const TaskReport& t = tasks[i];
      j << "    {\"name\": \"" << t.spec->name << "\", \"budget_us\": " << t.spec->budget_us
        << ", \"period_ticks\": " << t.spec->period_ticks << ", \"phase_ticks\": " << t.spec->phase_ticks << ", "
        << stats_json(t.all) << ", \"overruns\": " << t.all.overruns << ", \"pwcet_us\": " << num(t.pwcet_us)
        << ", \"stack_bytes\": " << (t.stack_bytes > 0 ? std::to_string(t.stack_bytes) : "null")
        << ", \"stack_saturated\": " << (t.stack_saturated ? "true" : "false")
        << ", \"stack_bound_bytes\": "
        << (stack.complete() && stack.entry_bound > 0 ? std::to_string(stack.entry_bound) : "null")
        << ", \"instrumented_runs\": " << t.instrumented_runs << ", \"underflow_runs\": " << t.underflow_runs
        << ", \"instructions\": " << count_or_null(t.instructions) << ", \"clean\": {" << stats_json(clean[i].all)
        << ", \"pwcet_us\": " << num(clean[i].pwcet_us) << "}, \"repeat_floor\": {" << stats_json(floors[i].all)
        << ", \"pwcet_us\": " << num(floors[i].pwcet_us) << "}, \"instructions_per_frame\": [";
      for (int f = 0; f < kFrames; ++f) {
        j << (f ? ", " : "") << (t.runs_in[static_cast<std::size_t>(f)] ? count_or_null(t.instructions_frame[static_cast<std::size_t>(f)]) : "null");
      }
      j << "], \"frames\": [";
      bool first = true;
      for (int f = 0; f < kFrames; ++f) {
        if (!t.runs_in[static_cast<std::size_t>(f)]) continue;
        const Stats& s = t.frame[static_cast<std::size_t>(f)];
        j << (first ? "" : ", ") << "{\"frame\": " << f << ", \"budget_us\": "
          << loop::task_budget_us(*t.spec, static_cast<std::uint32_t>(f)) << ", " << stats_json(s)
          << ", \"overruns\": " << s.overruns << ", \"bound_us\": " << num(t.bound_us[static_cast<std::size_t>(f)]) << "}";
        first = false;
      }
      j << "]";
      j << ", \"evt\": {\"block_size\": " << t.block << ", \"blocks\": " << t.blocks << ", \"gumbel_mu_us\": "
        << num(t.fit.mu) << ", \"gumbel_beta_us\": " << num(t.fit.beta, 4) << ", \"quantile_us\": " << num(t.evt_us)
        << ", \"ks_d\": " << num(t.quality.ks_d, 4) << ", \"ks_p\": " << num(t.quality.ks_p, 4)
        << ", \"ad_a2_star\": " << num(t.quality.ad_a2_star, 4) << ", \"ad_pass_5pct\": "
        << (t.quality.ad_pass_5pct ? "true" : "false") << ", \"lag1_autocorrelation\": " << num(t.lag1, 4)
        << ", \"runs_z\": " << num(t.runs.z, 3) << ", \"runs_p\": " << num(t.runs.p, 4) << "}";
      if (is_solver(*t.spec)) {
        j << ", \"max_at_cap_us\": " << num(t.max_forced_us) << ", \"max_not_forced_us\": " << num(t.max_unforced_us)
          << ", \"max_iterations_seen\": " << t.max_iterations_seen;
      }
      j << "}" << (i + 1 < tasks.size() ? "," : "") << "\n";
    }
    j << "  ],\n";
    j << "  \"frames\": [\n";
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const Frame& f = frames[i];
      j << "    {\"index\": " << f.index << ", \"frame_us\": " << num(f.frame_us, 0) << ", \"limit_us\": "
        << num(f.limit_us, 0) << ", \"budget_us\": " << f.budget_us << ", \"sum_max_us\": " << num(f.sum_max_us)
        << ", \"sum_bound_us\": " << num(f.sum_bound_us) << ", \"sum_bound_one_pass_us\": " << num(f.sum_bound_one_pass_us)
        << ", \"solver_bound_us\": " << num(f.solver_bound_us)
        << ", \"fast_p999_us\": " << num(f.fast_p999_us) << ", \"max_tick_us\": " << num(f.max_tick_us)
        << ", \"p999_tick_us\": " << num(f.p999_tick_us) << ", \"ticks\": " << f.ticks
        << ", \"max_tick_clean_us\": " << num(f.max_tick_clean_us) << ", \"p999_tick_clean_us\": "
        << num(f.p999_tick_clean_us) << ", \"clean_ticks\": " << f.clean_ticks
        << ", \"margin_us\": " << num(f.frame_us - f.sum_max_us) << ", \"instructions\": " << count_or_null(f.instructions)
        << ", \"tasks\": [";
      for (std::size_t k = 0; k < f.tasks.size(); ++k) {
        const FrameTask& t = f.tasks[k];
        j << (k ? ", " : "") << "{\"name\": \"" << kSchedule[t.task].name << "\", \"budget_us\": " << t.budget_us
          << ", \"max_us\": " << num(t.max_us) << ", \"bound_us\": " << num(t.bound_us)
          << ", \"instructions\": " << count_or_null(t.instructions) << "}";
      }
      j << "]}" << (i + 1 < frames.size() ? "," : "") << "\n";
    }
    j << "  ],\n";
    j << "  \"solvers\": [\n";
    for (const SolverReport* s : {&s1, &s2}) {
      j << "    {\"stage\": " << s->stage << ", \"task\": \"" << s->task << "\", \"cap\": " << s->cap
        << ", \"cap_path_iterations\": " << s->cap_path_iterations
        << ", \"cap_path_instructions\": " << count_or_null(s->cap_path_instructions)
        << ", \"bound_us\": " << num(s->bound_us) << ", \"setup_us\": " << num(s->setup_us)
        << ", \"finish_us\": " << num(s->finish_us) << ", \"setup_method\": \"" << s->setup_method
        << "\", \"setup_in_situ\": {\"samples\": " << s->setup_samples << ", \"setup_median_us\": "
        << num(s->setup_median_us) << ", \"setup_p99_us\": " << num(s->setup_p99_us) << ", \"finish_median_us\": "
        << num(s->finish_median_us) << ", \"finish_p99_us\": " << num(s->finish_p99_us) << "}"
        << ", \"iteration_instructions\": " << count_or_null(s->iteration_instructions)
        << ", \"setup_instructions\": " << count_or_null(s->setup_instructions)
        << ", \"finish_instructions\": " << count_or_null(s->finish_instructions)
        << ", \"worst_iteration_us\": " << num(s->sweep.per_iteration_us)
        << ", \"median_iteration_us\": " << num(s->sweep.median_iteration_us)
        << ", \"qp_fixed_us\": " << num(s->sweep.fixed_us) << ", \"largest_increment_us\": "
        << num(s->sweep.largest_increment_us) << ", \"problems\": " << s->sweep.problems
        << ", \"early_stops\": " << s->sweep.early_stops << ", \"iteration_us_per_problem\": [";
      for (std::size_t k = 0; k < s->sweep.slopes.size(); ++k) j << (k ? ", " : "") << num(s->sweep.slopes[k], 3);
      {
        // The iteration's cost against the free inputs (stance feet): min and max per count.
        std::map<int, std::pair<double, double>> by;
        for (const auto& [n, us] : s->sweep.by_free_inputs) {
          auto it = by.find(n);
          if (it == by.end()) by[n] = {us, us};
          else it->second = {std::min(it->second.first, us), std::max(it->second.second, us)};
        }
        j << "], \"iteration_us_by_free_inputs\": [";
        bool first = true;
        for (const auto& [n, mm] : by) {
          j << (first ? "" : ", ") << "{\"free_inputs\": " << n << ", \"min_us\": " << num(mm.first, 2)
            << ", \"max_us\": " << num(mm.second, 2) << "}";
          first = false;
        }
      }
      j << "], \"schedule_iteration_us\": " << s->schedule_iteration_us
        << ", \"schedule_setup_us\": " << s->schedule_setup_us << ", \"iteration_within_schedule\": "
        << (s->iteration_within_schedule ? "true" : "false") << ", \"setup_within_schedule\": "
        << (s->setup_within_schedule ? "true" : "false") << ", \"forced_solves\": " << s->forced_solves
        << ", \"forced_at_cap\": " << s->forced_at_cap << ", \"counted_iterations\": \"" << s->counted_iterations
        << "\"}" << (s == &s1 ? "," : "") << "\n";
    }
    j << "  ],\n";
    j << "  \"stage2_cap_path_status\": {";
    {
      bool first = true;
      for (const auto& [k, n] : rec->stage2_forced_status) {
        j << (first ? "" : ", ") << "\"" << k << "\": " << n;
        first = false;
      }
    }
    j << "},\n";
    j << "  \"late_fast_tasks\": " << late_fast_tasks << ",\n";
    j << "  \"lateness\": {\"late_frames\": " << rec->lateness.late_frames << ", \"late_by_solver_frames\": "
      << rec->lateness.late_by_solver_frames << ", \"fast_rows_per_frame\": " << fast_rows << ", \"largest_delay_us\": "
      << num(rec->lateness.largest_delay_us) << ", \"fast_task_overruns\": " << rec->fast_overruns
      << ", \"late_fast_tasks_clean\": " << late_fast_tasks_clean << ", \"late_frames_clean\": "
      << rec->lateness_clean.late_frames << ", \"late_by_solver_frames_clean\": " << rec->lateness_clean.late_by_solver_frames
      << ", \"largest_delay_clean_us\": " << num(rec->lateness_clean.largest_delay_us) << ", \"fast_task_overruns_clean\": "
      << rec->fast_overruns_clean << "},\n";
    j << "  \"disturbed_ticks\": {\"any\": " << rec->switched_ticks << ", \"context_switch\": " << rec->cswitch_ticks
      << ", \"page_fault\": " << rec->fault_ticks << "},\n";
    j << "  \"steal_seconds\": " << num(steal_s, 2) << ",\n";
    j << "  \"passes\": [";
    for (std::size_t p = 0; p < pass_figures.size(); ++p) {
      const PassFigures& f = pass_figures[p];
      j << (p ? ", " : "") << "{\"pass\": " << p + 1 << ", \"disturbed_ticks\": " << f.disturbed
        << ", \"max_tick_us\": " << num(f.max_tick_us) << ", \"max_tick_clean_us\": " << num(f.max_tick_clean_us)
        << ", \"late_fast_tasks\": " << f.late_fast << ", \"late_fast_tasks_clean\": " << f.late_fast_clean
        << ", \"max_tick_clean_in_other_passes_us\": [";
      for (std::size_t q = 0; q < f.same_tick_elsewhere_us.size(); ++q) j << (q ? ", " : "") << num(f.same_tick_elsewhere_us[q]);
      j << "]}";
    }
    j << "],\n";
    j << "  \"repeat_floor_ticks\": {\"ticks\": " << floor_ticks.ticks << ", \"disturbed_in_every_pass\": "
      << floor_ticks.disturbed_in_every_pass << ", \"max_tick_us\": " << num(floor_ticks.max_tick_us)
      << ", \"late_frames\": " << floor_ticks.lateness.late_frames << ", \"late_by_solver_frames\": "
      << floor_ticks.lateness.late_by_solver_frames << ", \"late_fast_tasks\": " << late_fast_tasks_floor
      << ", \"largest_delay_us\": " << num(floor_ticks.lateness.largest_delay_us) << "},\n";
    j << "  \"targets\": {\"limit_us\": " << num(target_us, 0) << ", \"worst_frame_bound_us\": " << num(worst_bound)
      << ", \"worst_frame_bound_ok\": " << (worst_bound <= target_us ? "true" : "false")
      << ", \"worst_frame_bound_one_pass_us\": " << num(worst_bound_one_pass)
      << ", \"max_tick_us\": " << num(worst_tick) << ", \"max_tick_ok\": " << (worst_tick <= target_us ? "true" : "false")
      << ", \"max_tick_clean_us\": " << num(worst_clean_tick) << ", \"max_tick_clean_ok\": "
      << (worst_clean_tick <= target_us ? "true" : "false")
      << ", \"late_fast_tasks_ok\": " << (late_fast_tasks == 0 ? "true" : "false")
      << ", \"times_emulated\": " << (emulated_times ? "true" : "false") << "},\n";
    j << "  \"robot_computer\": {\"name\": \"" << json_escape(o.robot_name) << "\", \"instructions_per_us\": "
      << num(o.robot_ipus, 1) << ", \"counted_with\": " << (cg.method ? "\"" + std::string(cg.method) + "\"" : "null")
      << ", \"known\": " << (robot.known ? "true" : "false") << ", \"worst_frame\": " << robot.worst_frame
      << ", \"worst_frame_instructions\": " << num(robot.worst_frame_instructions, 0)
      << ", \"worst_frame_us\": " << num(robot.worst_frame_us, 1) << ", \"worst_frame_load\": "
      << num(robot.worst_frame_load, 4) << ", \"min_instructions_per_us_budgets\": " << num(robot.min_ipus_budgets, 1)
      << ", \"min_budgets_decided_by\": \"" << robot.min_ipus_budgets_at << "\", \"min_instructions_per_us_frame_limit\": "
      << num(robot.min_ipus_frame_limit, 1) << ", \"min_instructions_per_us_tick\": " << num(robot.min_ipus_tick, 1)
      << ", \"period_instructions\": " << num(robot.period_instructions, 0) << ", \"period_us\": "
      << num(robot.period_us, 1) << ", \"min_instructions_per_us_period\": " << num(robot.min_ipus_period, 1)
      << ", \"schedule_needs\": \"" << json_escape(robot.option) << "\", \"host_instructions_per_us\": "
      << num(host_ipus, 1) << "},\n";
    const RunRecord* off = o.no_ftz ? rec.get() : cmp.get();
    j << "  \"ftz\": {\"main_pass\": \"" << ftz_state << "\", \"instrumented_ticks\": " << inst.ticks
      << ", \"underflow_runs_without_ftz\": ";
    if (off != nullptr) {
      j << "{";
      for (int i = 0; i < kTaskCount; ++i) {
        j << (i ? ", " : "") << "\"" << kSchedule[static_cast<std::size_t>(i)].name << "\": ["
          << off->underflow_runs[static_cast<std::size_t>(i)] << ", " << off->probe_runs[static_cast<std::size_t>(i)] << "]";
      }
      j << "}";
    } else {
      j << "null";
    }
    j << ", \"comparison\": ";
    if (cmp) {
      j << "[";
      bool first = true;
      for (std::size_t i = 0; i < tasks.size(); ++i) {
        auto row = [&](int f, const Stats& a, const Stats& b) {
          j << (first ? "" : ", ") << "{\"name\": \"" << tasks[i].spec->name << "\", \"frame\": "
            << (f < 0 ? std::string("null") : std::to_string(f)) << ", \"with_ftz\": {" << stats_json(a)
            << "}, \"without_ftz\": {" << stats_json(b) << "}}";
          first = false;
        };
        row(-1, tasks[i].all, tasks_cmp[i].all);
        if (tasks[i].spec->id == TaskId::Stage2) {
          for (int f = 0; f < kFrames; ++f) row(f, tasks[i].frame[static_cast<std::size_t>(f)], tasks_cmp[i].frame[static_cast<std::size_t>(f)]);
        }
      }
      j << "]";
    } else {
      j << "null";
    }
    j << "},\n";
    j << "  \"static_memory_bytes\": " << static_memory << ",\n";
    j << "  \"static_memory\": {\"firmware_object_bytes\": " << firmware_object << ", \"libraries\": [";
    for (std::size_t i = 0; i < libs.size(); ++i) {
      j << (i ? ", " : "") << "{\"name\": \"" << libs[i].name << "\", \"text\": " << libs[i].text
        << ", \"data\": " << libs[i].data << ", \"bss\": " << libs[i].bss << "}";
    }
    j << "], \"text_bytes\": " << lib_text << ", \"data_bytes\": " << lib_data << ", \"bss_bytes\": " << lib_bss << "},\n";
    j << "  \"stack\": {\"call_graph_files\": " << stack.files << ", \"complete\": "
      << (stack.complete() ? "true" : "false") << ", \"objects_without_call_graph\": " << stack.missing.size()
      << ", \"entry_bound_bytes\": " << (stack.entry_bound > 0 ? std::to_string(stack.entry_bound) : "null") << ", \"task_call_bound_bytes\": "
      << stack.task_bound << ", \"hal_call_bound_bytes\": " << stack.hal_bound << ", \"executive_bytes\": "
      << stack.executive_bytes << ", \"paint_bytes\": " << kPaintBytes << ", \"functions_without_frame\": "
      << stack.unknown << "},\n";
    j << "  \"instructions_note\": \"" << json_escape(cg.note) << "\",\n";
    j << "  \"instructions_method\": " << (cg.method ? "\"" + std::string(cg.method) + "\"" : std::string("null"))
      << ",\n";
    j << "  \"instructions_window_total\": " << (cg.window_total >= 0.0 ? num(cg.window_total, 0) : "null") << ",\n";
    j << "  \"instructions_window_ticks\": " << cg.per_tick.size() << ",\n";
    j << "  \"solves\": {\"stage1\": " << rec->stage1_solves << ", \"stage2\": " << rec->stage2_solves
      << ", \"stage1_forced\": " << rec->stage1_forced << ", \"stage2_forced\": " << rec->stage2_forced
      << ", \"stage1_forced_at_cap\": " << rec->stage1_forced_at_cap << ", \"stage2_forced_at_cap\": "
      << rec->stage2_forced_at_cap << ", \"stage1_unsolved_outside_bursts\": " << rec->stage1_failed_free
      << ", \"stage2_unsolved_outside_bursts\": " << rec->stage2_failed_free << "},\n";
    j << "  \"load_average\": {\"before\": \"" << load_before << "\", \"after\": \"" << load_after << "\"},\n";
    j << "  \"run_seconds\": " << num(run_s, 1) << "\n";
    j << "}\n";
  }

  // Histograms (matplotlib, next to this program).
  std::string plot_note;
  {
    const fs::path script = fs::path(self_exe()).parent_path() / "plot_wcet.py";
    const std::string cmd = "/usr/bin/python3 '" + script.string() + "' '" + dir.string() + "' > '" +
                            (dir / "plot.log").string() + "' 2>&1";
    plot_note = fs::exists(script) && std::system(cmd.c_str()) == 0 ? "" : " (plotting failed: see plot.log)";
  }

  // ---- the markdown report ----
  std::ofstream md(dir / "wcet-report.md");
  md << "# WCET report\n\n";
  md << "- Platform: " << plat.summary() << " (build: " << LOCOPUSH_WCET_TARGET << ", " << plat.compiler << ")\n";
  md << "- Clock: " << clock << "\n";
  md << "- Run: " << o.cycles << " ticks (" << num(o.cycles * 1e-3, 1) << " s simulated, " << num(run_s, 1)
     << " s wall" << (cmp ? ", with the comparison pass" : "") << ") in " << rec->episodes << " episodes, flush-to-zero "
     << ftz_state << "; " << rec->stage1_solves << " stage 1 solves, " << rec->stage2_solves
     << " stage 2 solves. On the cap path (one MPC period every " << kBurstPeriodTicks << " ticks): "
     << rec->stage1_forced << " stage 1 solves (" << rec->stage1_forced_at_cap << " ran all " << loop::kStage1Cap
     << " iterations), " << rec->stage2_forced << " stage 2 solves (" << rec->stage2_forced_at_cap << " ran all "
     << loop::kStage2Cap << "). Outside the bursts " << rec->stage1_failed_free << " stage 1 and "
     << rec->stage2_failed_free << " stage 2 solves ended unsolved.\n";
  md << "- Load average (/proc/loadavg) before the run: " << load_before << "; after: " << load_after << " ("
     << sysconf(_SC_NPROCESSORS_ONLN) << " CPUs online); steal time during the run " << num(steal_s, 2) << " s; "
     << rec->switched_ticks << " of " << rec->tick_us.size() << " ticks were disturbed (getrusage around the tick: "
     << rec->cswitch_ticks << " with a context switch, another process ran on the CPU; " << rec->fault_ticks
     << " with a page fault, which a robot that locks and prefaults its memory does not take); the figures "
        "\"undisturbed\" leave those ticks out\n";
  if (plat.emulated) md << "- **Timings are emulated (qemu-user): they say nothing about the robot computer's speed.**\n";

  md << "\n## Targets\n\n| target | figure | met |\n|---|---:|---|\n";
  md << "| worst frame by bound (sum of per-task bounds, solver slices at their worst iteration) <= " << num(target_us, 0)
     << " us | " << num(worst_bound, 1) << " us | " << (worst_bound <= target_us ? "yes" : "**no**")
     << (emulated_times ? " (emulated)" : "") << " |\n";
  md << "| (for comparison, not a target: the same with the 1 kHz rows at the first pass's pWCET) | "
     << num(worst_bound_one_pass, 1) << " us | |\n";
  md << "| largest measured tick <= " << num(target_us, 0) << " us | " << num(worst_tick, 1) << " us | "
     << (worst_tick <= target_us ? "yes" : "**no**") << (emulated_times ? " (emulated)" : "") << " |\n";
  md << "| largest measured tick undisturbed <= " << num(target_us, 0) << " us | " << num(worst_clean_tick, 1)
     << " us | " << (worst_clean_tick <= target_us ? "yes" : "**no**") << (emulated_times ? " (emulated)" : "") << " |\n";
  md << "| 1 kHz task starts delayed by a solver (late_fast_tasks) = 0 | " << late_fast_tasks << " (undisturbed: "
     << late_fast_tasks_clean << ") | " << (late_fast_tasks == 0 ? "yes" : "**no**") << (emulated_times ? " (emulated)" : "")
     << " |\n";
  md << "| stage 1 cap path runs all " << loop::kStage1Cap << " iterations | " << s1.cap_path_iterations << " | "
     << (s1.cap_path_iterations == loop::kStage1Cap ? "yes" : "**no**") << " |\n";
  md << "| stage 2 cap path runs all " << loop::kStage2Cap << " iterations | " << s2.cap_path_iterations << " | "
     << (s2.cap_path_iterations == loop::kStage2Cap ? "yes" : "**no**") << " |\n";
  md << "| worst stage 1 iteration <= kStage1IterationUs (" << loop::kStage1IterationUs << " us) | "
     << num(s1.sweep.per_iteration_us, 2) << " us | " << (s1.iteration_within_schedule ? "yes" : "**no, exceeds the schedule's constant**")
     << (emulated_times ? " (emulated)" : "") << " |\n";
  md << "| worst stage 2 iteration <= kStage2IterationUs (" << loop::kStage2IterationUs << " us) | "
     << num(s2.sweep.per_iteration_us, 2) << " us | " << (s2.iteration_within_schedule ? "yes" : "**no, exceeds the schedule's constant**")
     << (emulated_times ? " (emulated)" : "") << " |\n";
  md << "| stage 1 set-up <= kStage1SetupUs (" << loop::kStage1SetupUs << " us) | " << num(s1.setup_us, 1) << " us | "
     << (s1.setup_within_schedule ? "yes" : "**no, exceeds the schedule's constant**") << (emulated_times ? " (emulated)" : "")
     << " |\n";
  md << "| stage 2 set-up <= kStage2SetupUs (" << loop::kStage2SetupUs << " us) | " << num(s2.setup_us, 1) << " us | "
     << (s2.setup_within_schedule ? "yes" : "**no, exceeds the schedule's constant**") << (emulated_times ? " (emulated)" : "")
     << " |\n";
  md << "\nLateness: a robot's frame starts at its tick, or when the previous frame ends if that is later. Over the "
        "run's ticks " << rec->lateness.late_frames << " frames would have started late (largest delay "
     << num(rec->lateness.largest_delay_us, 1) << " us), " << rec->lateness.late_by_solver_frames << " of them only because of solver "
        "rows (the same timeline without the solver rows is on time): " << late_fast_tasks << " 1 kHz task starts ("
     << fast_rows << " per frame). In each frame the 1 kHz rows run before the solvers, so a solver can delay them only "
        "that way; runs of 1 kHz tasks above their own budgets: " << rec->fast_overruns << " (" << rec->fast_overruns_clean
     << " in ticks undisturbed). Over the ticks undisturbed alone (a tick with one starts the timeline "
        "anew): " << rec->lateness_clean.late_frames << " late frames, " << rec->lateness_clean.late_by_solver_frames << " because of "
        "solver rows (largest delay " << num(rec->lateness_clean.largest_delay_us, 1) << " us).\n";

  md << "\n## Tasks\n\n";
  md << "| task | budget us | samples | min | median | p99 | p99.9 | max | overruns | pWCET 1e-9 | stack B | instructions |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const TaskReport& t : tasks) {
    md << "| " << t.spec->name << " | " << t.spec->budget_us << " | " << t.all.samples << " | " << num(t.all.min_us, 1)
       << " | " << num(t.all.median_us, 1) << " | " << num(t.all.p99_us, 1) << " | " << num(t.all.p999_us, 1) << " | "
       << num(t.all.max_us, 1) << " | " << t.all.overruns << " | " << num(t.pwcet_us, 1) << " | "
       << (t.stack_bytes > 0 ? std::to_string(t.stack_bytes) + (t.stack_saturated ? "+" : "") : "?") << " | "
       << count_or_dash(t.instructions) << " |\n";
  }
  md << "\nUndisturbed ticks only (us): ";
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    md << tasks[i].spec->name << " p99.9 " << num(clean[i].all.p999_us, 1) << ", max " << num(clean[i].all.max_us, 1)
       << ", pWCET " << num(clean[i].pwcet_us, 1) << "; ";
  }
  md << "\nRepeat floor (" << passes.size() << " passes; run by run the least undisturbed time; the 1 kHz rows' "
        "bounds), us: ";
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    md << tasks[i].spec->name << " p99.9 " << num(floors[i].all.p999_us, 1) << ", max " << num(floors[i].all.max_us, 1)
       << ", pWCET " << num(floors[i].pwcet_us, 1) << "; ";
  }
  md << "\n";
  md << "\nTimes in us. Stage 2 runs in every frame (its budget above is its largest frame's); its slices:\n\n";
  md << "| stage 2 in frame | iterations | budget us | samples | median | p99 | p99.9 | max | overruns | bound us | instructions |\n";
  md << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (int f = 0; f < kFrames; ++f) {
    const TaskReport& t = tasks[kStage2];
    const Stats& s = t.frame[static_cast<std::size_t>(f)];
    md << "| " << f << " | " << loop::kStage2SliceIterations[static_cast<std::size_t>(f % kPeriod)] << " | "
       << loop::task_budget_us(*t.spec, static_cast<std::uint32_t>(f)) << " | " << s.samples << " | "
       << num(s.median_us, 1) << " | " << num(s.p99_us, 1) << " | " << num(s.p999_us, 1) << " | " << num(s.max_us, 1)
       << " | " << s.overruns << " | " << num(t.bound_us[static_cast<std::size_t>(f)], 1) << " | "
       << count_or_dash(t.instructions_frame[static_cast<std::size_t>(f)]) << " |\n";
  }
  md << "\nHistograms: `hist-<task>.png`" << plot_note << ".\n";

  md << "\n## Minor frames\n\n";
  md << "| frame | tasks | budgets us | sum of maxima us | sum of bounds us (solver rows) | 1 kHz rows' p99.9 us | "
        "largest tick us | p99.9 tick us | largest tick undisturbed us | instructions |\n";
  md << "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Frame& f : frames) {
    md << "| " << f.index << " | " << f.names() << " | " << f.budget_us << " | " << num(f.sum_max_us, 1) << " | "
       << num(f.sum_bound_us, 1) << " (" << num(f.solver_bound_us, 1) << ") | " << num(f.fast_p999_us, 1) << " | "
       << num(f.max_tick_us, 1) << " | " << num(f.p999_tick_us, 1) << " | " << num(f.max_tick_clean_us, 1) << " | "
       << count_or_dash(f.instructions) << " |\n";
  }
  md << "\nAgainst the 1000 us tick and the schedule's limit of " << loop::kFrameLimitUs << " us for a frame's budgets. "
        "The bound of a 1 kHz task is the pWCET of its repeat floor (run by run, the least undisturbed time over the "
        "passes: what repeats in every pass is the task's, a pause of the machine in one pass is not); stage 1's is its solver bound; a stage 2 slice's is its iterations x "
        "the worst iteration, plus the set-up in the period's first frame and the end of the solve in its last. The "
        "largest tick is the largest sum of one real tick's task times (the executive's own clock reads and "
        "bookkeeping between the rows are not in it).\n";

  md << "\n## Passes\n\nEvery pass runs the same episodes (each right after the first pass's; the figures above are the first "
        "pass's):\n\n| pass | disturbed ticks | largest tick us | largest undisturbed tick us | that tick in the "
        "other passes us | late_fast_tasks (undisturbed) |\n|---:|---:|---:|---:|---:|---:|\n";
  for (std::size_t p = 0; p < pass_figures.size(); ++p) {
    const PassFigures& f = pass_figures[p];
    md << "| " << p + 1 << " | " << f.disturbed << " | " << num(f.max_tick_us, 1) << " | " << num(f.max_tick_clean_us, 1)
       << " | ";
    for (std::size_t q = 0; q < f.same_tick_elsewhere_us.size(); ++q) md << (q ? " / " : "") << num(f.same_tick_elsewhere_us[q], 1);
    md << (f.same_tick_elsewhere_us.empty() ? "-" : "") << " | " << f.late_fast << " (" << f.late_fast_clean << ") |\n";
  }
  md << "\nThe ticks' repeat floor (at every tick the least undisturbed time over the passes, a tick one pass really "
        "measured; " << floor_ticks.disturbed_in_every_pass << " ticks were disturbed in every pass): largest tick "
     << num(floor_ticks.max_tick_us, 1) << " us; on its timeline " << floor_ticks.lateness.late_frames << " frames would start "
        "late, " << floor_ticks.lateness.late_by_solver_frames << " of them because of solver rows (late_fast_tasks "
     << late_fast_tasks_floor << ", largest delay " << num(floor_ticks.lateness.largest_delay_us, 1) << " us).\n";
  md << "\n## Solvers\n\n";
  md << "Every " << kBurstPeriodTicks << " ticks one MPC period runs with the solvers on their cap path "
        "(`Firmware::force_solver_iteration_cap`): no convergence or divergence exit, and the centring keeps mu above "
        "a floor, so every solve runs all of its capped iterations. Stage 2's cap-path solves fail by design and are "
        "not released, so their iterations are read from a copy of the solver taken after the first slice and run to "
        "its end (the same iterates). A random sample of the run's other closed-loop problems is solved again on the "
        "cap path with the iteration cap set to k = 0..cap (the fastest of " << repeats << " solves per k): the worst "
        "problem's least-squares slope of T(k) is the worst iteration. The set-up is the task's work besides its "
        "iterations in its first frame (stage 1: reference, problem build, QP start and end; stage 2: input "
        "assembly, problem build, QP start), the end stage 2's last slice does besides its " << loop::kStage2SliceIterations[kPeriod - 1] << " iterations (the last "
        "evaluation, the cap's check, the release). With instruction counts they are counted (a task's run less its "
        "iterations' instructions: stage 2's middle slice is " << loop::kStage2SliceIterations[1] << " whole iterations, stage 1's iteration is its "
        "problem solved at k = cap less k = 0) and timed at the worst iteration's rate; in situ they are the same "
        "differences in time over the undisturbed cap-path solves (stage 1: the task less T(cap) - T(0) of its "
        "problem re-solved; stage 2: the first slice less " << loop::kStage2SliceIterations[0] << "/" << loop::kStage2SliceIterations[1] << " of the second, the last less the second). The bound "
        "takes the larger of the counted figure and the in-situ median (the set-up does not run at an iteration's "
        "rate); without counts, the in-situ 99th percentile, which on a shared machine is mostly noise. Set-up "
        "here: " << s1.setup_method << ".\n\n";
  md << "| stage | cap | cap-path iterations | cap-path solves at the cap | set-up us | end us | worst iteration us | "
        "median iteration us | bound us | schedule: set-up, iteration us | instructions: iteration, set-up, end | "
        "cap-path instructions | in situ set-up us (median, p99) |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const SolverReport* s : {&s1, &s2}) {
    md << "| " << s->stage << " (" << s->task << ") | " << s->cap << " | " << s->cap_path_iterations << " | "
       << s->forced_at_cap << " of " << s->forced_solves << " | " << num(s->setup_us, 1) << " | "
       << num(s->finish_us, 1) << " | " << num(s->sweep.per_iteration_us, 2) << " | "
       << num(s->sweep.median_iteration_us, 2) << " | " << num(s->bound_us, 1) << " | " << s->schedule_setup_us
       << ", " << s->schedule_iteration_us << " | " << count_or_dash(s->iteration_instructions) << ", "
       << count_or_dash(s->setup_instructions) << ", " << count_or_dash(s->finish_instructions) << " | "
       << count_or_dash(s->cap_path_instructions) << " | " << num(s->setup_median_us, 1) << ", "
       << num(s->setup_p99_us, 1) << " |\n";
  }
  md << "\nQP fixed cost T(0) (start, one evaluation, the cap's check; cold or warm): stage 1 " << num(s1.sweep.fixed_us, 1)
     << " us, stage 2 " << num(s2.sweep.fixed_us, 1) << " us. Largest single-iteration increment seen (timer noise "
        "and preemption included): stage 1 " << num(s1.sweep.largest_increment_us, 1) << " us, stage 2 "
     << num(s2.sweep.largest_increment_us, 1) << " us. Re-solves stopped before the cap: " << s1.sweep.early_stops
     << " + " << s2.sweep.early_stops << ". Stage 2 cap-path outcomes:";
  for (const auto& [k, n] : rec->stage2_forced_status) md << " " << k << " " << n << ";";
  md << "\n";
  for (const SolverReport* s : {&s1, &s2}) {
    if (!s->iteration_within_schedule || !s->setup_within_schedule) {
      md << "\n**Stage " << s->stage << "'s measured ";
      if (!s->iteration_within_schedule) {
        md << "worst iteration (" << num(s->sweep.per_iteration_us, 2) << " us) exceeds kStage" << s->stage
           << "IterationUs (" << s->schedule_iteration_us << " us)";
      }
      if (!s->iteration_within_schedule && !s->setup_within_schedule) md << " and its ";
      if (!s->setup_within_schedule) {
        md << "set-up (" << num(s->setup_us, 1) << " us) exceeds kStage" << s->stage << "SetupUs ("
           << s->schedule_setup_us << " us)";
      }
      md << " on this machine" << (emulated_times ? " (emulated: not meaningful)" : "") << ".**\n";
    }
  }

  md << "\n## Instructions and the robot computer\n\n" << cg.note << ".";
  if (!cg.driver_line.empty()) md << " Driver: " << cg.driver_line << ".";
  md << "\n";
  if (cg.ran) {
    md << "\nPer frame (the sum of each task's largest run in that frame): ";
    for (const Frame& f : frames) md << "frame " << f.index << " " << count_or_dash(f.instructions) << "; ";
    md << "a whole cap-path solve: stage 1 " << count_or_dash(s1.cap_path_instructions) << ", stage 2 "
       << count_or_dash(s2.cap_path_instructions) << " (its three slices).\n";
    if (std::isfinite(host_ipus)) {
      md << "\nThis machine runs a stage 2 iteration (" << num(s2.iteration_instructions, 0) << " instructions) at "
         << num(host_ipus, 0) << " instructions per us (median iteration time; "
         << (emulated_times ? "emulated, not a machine's speed" : "for scale") << ").\n";
    }
  }
#if defined(__aarch64__)
  if (robot.known) {
    md << "\nOn the robot computer, " << o.robot_name << " = " << num(o.robot_ipus, 0) << " aarch64 instructions per "
          "us: the worst frame (" << robot.worst_frame << ", " << num(robot.worst_frame_instructions, 0)
       << " instructions) takes " << num(robot.worst_frame_us, 0) << " us, " << num(100.0 * robot.worst_frame_load, 1)
       << " % of the 1 ms tick. The schedule still fits (every task within its frame's budget) down to "
       << num(robot.min_ipus_budgets, 0) << " instructions per us (decided by " << robot.min_ipus_budgets_at
       << "); every frame within the " << loop::kFrameLimitUs << " us limit down to " << num(robot.min_ipus_frame_limit, 0)
       << ", within the tick down to " << num(robot.min_ipus_tick, 0) << ". The MPC period's three frames together: "
       << num(robot.period_instructions, 0) << " instructions, " << num(robot.period_us, 0) << " us of its "
       << kFrames * loop::kTickUs << " us (within 3 x " << loop::kFrameLimitUs << " us down to "
       << num(robot.min_ipus_period, 0) << " instructions per us). On that machine the schedule needs: "
       << robot.option << ". Instruction counts are not cycles: docs/wcet.md says where the rate comes from and "
          "what it leaves out.\n";
  }
#else
  md << "\nThe load on a robot computer is stated from the aarch64 build's counts (its report under qemu); these are "
        "x86-64 instructions.\n";
#endif

  md << "\n## Flush-to-zero\n\n";
  md << "The main pass ran with flush-to-zero " << ftz_state << " (the simulator wraps every firmware tick in "
        "`FlushToZeroScope`; `--no-ftz` turns it off around every task through the probe). The instrumented pass ("
     << inst.ticks << " ticks) watched the underflow flag around every run: runs that raised it, i.e. made a result "
        "that " << (o.no_ftz ? "was subnormal" : "flush-to-zero replaced by zero") << ":";
  for (const TaskReport& t : tasks) md << " " << t.spec->name << " " << t.underflow_runs << " of " << t.instrumented_runs << ";";
  if (const RunRecord* off = o.no_ftz ? rec.get() : cmp.get()) {
    md << " Without flush-to-zero (the probe reads and clears the flag around every run), runs that made a "
          "subnormal result:";
    for (int i = 0; i < kTaskCount; ++i) {
      md << " " << kSchedule[static_cast<std::size_t>(i)].name << " " << off->underflow_runs[static_cast<std::size_t>(i)]
         << " of " << off->probe_runs[static_cast<std::size_t>(i)] << ";";
    }
  }
  md << "\n";
  if (cmp) {
    md << "\nThe comparison pass ran the same episodes, each right after the main pass's, with flush-to-zero off "
          "around every task (us, with / without):\n\n";
    md << "| task | median | p99 | p99.9 | max |\n|---|---:|---:|---:|---:|\n";
    auto row = [&](const std::string& name, const Stats& a, const Stats& b) {
      md << "| " << name << " | " << num(a.median_us, 1) << " / " << num(b.median_us, 1) << " | " << num(a.p99_us, 1)
         << " / " << num(b.p99_us, 1) << " | " << num(a.p999_us, 1) << " / " << num(b.p999_us, 1) << " | "
         << num(a.max_us, 1) << " / " << num(b.max_us, 1) << " |\n";
    };
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      row(tasks[i].spec->name, tasks[i].all, tasks_cmp[i].all);
      if (tasks[i].spec->id == TaskId::Stage2) {
        for (int f = 0; f < kFrames; ++f) {
          row("stage2_mpc, frame " + std::to_string(f), tasks[i].frame[static_cast<std::size_t>(f)],
              tasks_cmp[i].frame[static_cast<std::size_t>(f)]);
        }
      }
    }
  }

  md << "\n## Probabilistic WCET (extreme-value theory)\n\n";
  md << "Block maxima of each task's run times, a Gumbel law fitted by maximum likelihood, the per-run quantile "
        "at an exceedance probability of 1e-9 (a block of B runs exceeds with 1-(1-1e-9)^B). The reported pWCET "
        "is the larger of that quantile and the measured maximum. Goodness of fit: Kolmogorov-Smirnov (p "
        "optimistic, the parameters come from the same data) and Anderson-Darling A*^2 against 0.757 (5 %). "
        "Independence of the maxima: lag-1 autocorrelation (|r| < 1.96/sqrt(n) at 5 %) and a runs test.\n\n";
  md << "| task | B | blocks | mu us | beta us | quantile us | KS D | KS p | AD A*^2 | AD 5 % | lag-1 r | runs p |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|\n";
  for (const TaskReport& t : tasks) {
    md << "| " << t.spec->name << " | " << t.block << " | " << t.blocks << " | " << num(t.fit.mu, 2) << " | "
       << num(t.fit.beta, 3) << " | " << num(t.evt_us, 1) << " | " << num(t.quality.ks_d, 3) << " | "
       << num(t.quality.ks_p, 3) << " | " << num(t.quality.ad_a2_star, 2) << " | "
       << (t.quality.ad_pass_5pct ? "pass" : "fail") << " | " << num(t.lag1, 3) << " | " << num(t.runs.p, 3) << " |\n";
  }
  md << "\nWhere a test fails, the estimate rests on assumptions the data do not support: the run times of this "
        "closed loop are neither independent (the robot's state carries from tick to tick) nor identically "
        "distributed (modes, gait phases, the cap bursts, stage 2's three slices); on a shared virtual machine the "
        "tail also holds the host's preemptions. Read the pWCET as a figure to compare runs, not as a guarantee.\n";

  md << "\n## Stack and memory\n\n";
  md << "- Stack per task, measured: in the instrumented pass the probe paints " << kPaintBytes / 1024
     << " KiB below its frame before every run and finds the deepest word the run changed, from the stack pointer "
        "at the tool's call of the firmware's `run` (so the firmware's thunk, `run` and everything below, libm "
        "included). A `+` marks a run that reached the paint's end.\n";
  md << "- Static bound of any task run through the interface: " << (stack.entry_bound > 0 ? std::to_string(stack.entry_bound) + " B" : std::string("not known"))
     << (stack.entry_from.empty() ? "" : " (" + stack.entry_from.substr(0, stack.entry_from.find(" [with")) + ")")
     << ", the deepest path in GCC's call graphs (" << stack.files << " `*.ci` files of the firmware, mpc and hal "
        "libraries) from the executive's entries, found by signature: `run(TaskId)` and the static member of the "
        "probe's `RunFn` shape. The executive's table call counts as the deepest `void ()` member of the Firmware "
        "class (" << stack.task_bound << " B), a HAL interface call as the deepest robot-side implementation ("
     << stack.hal_bound << " B). Functions outside these libraries (libm, libc: " << stack.unknown
     << ") are not in it; the executive's own frame (tick) adds " << stack.executive_bytes << " B above"
     << (stack.cycle ? "; a call cycle was found" : "") << ".";
  if (!stack.missing.empty()) {
    md << " **Incomplete:** " << stack.missing.size() << " objects have a stack-usage file but no call graph (a "
          "compiler cache restores the object and its `.su` without the `.ci`; rebuild them without the cache, e.g. "
          "`CCACHE_DISABLE=1`), so the figure above is not a bound:";
    for (const std::string& m : stack.missing) md << " `" << m << "`";
  }
  md << "\n";
  md << "- Static memory: the Firmware object " << firmware_object << " B (one object in static storage); the "
        "libraries' .data " << lib_data << " B and .bss " << lib_bss << " B (.text " << lib_text << " B):\n\n";
  md << "| library | .text | .data | .bss |\n|---|---:|---:|---:|\n";
  for (const LibrarySize& l : libs) md << "| " << l.name << " | " << l.text << " | " << l.data << " | " << l.bss << " |\n";

  md << "\n## The run\n\n";
  for (const std::string& l : rec->episode_lines) md << "- " << l << "\n";
  md << "\nTicks per mode:";
  for (int m = 0; m < loop::kModeCount; ++m) {
    if (rec->mode_ticks[m]) md << " " << loop::to_string(static_cast<Mode>(m)) << " " << rec->mode_ticks[m] << ";";
  }
  md << "\nStance patterns while walking (FR FL RR RL bits, ticks):";
  for (const auto& [mask, n] : rec->contact_patterns) md << " " << mask << ": " << n << ";";
  md << "\nFaults the supervisor reacted to:";
  for (const auto& [name, n] : rec->faults) md << " " << name << " x" << n << ";";
  md << "\n\n## What this report cannot know here\n\n";
  md << "- This machine " << (plat.hypervisor ? "is a virtual machine" : "may share its CPU") << " and runs "
     << (plat.preempt_rt ? "PREEMPT_RT" : "no PREEMPT_RT kernel")
     << ": preemption by the host and other processes lands in the measured times, and nothing here ran "
        "with SCHED_FIFO, mlockall or an isolated CPU. The robot's figures can be better (no neighbours) or worse "
        "(a slower CPU, cache and memory behaviour of its own).\n";
  if (plat.emulated) md << "- Under qemu-user every time is the emulator's, not the target's.\n";
  md << "- Measurement is not proof: the longest path seen is not necessarily the longest path there is; the "
        "cap bursts and faults push the run toward the known worst paths, the solver bound covers the QP's "
        "iterations at their worst measured cost, and the stack figures come from a paint and the compiler's call "
        "graphs.\n";
  md << "\n## On the robot\n\n";
  md << "Build the `aarch64` (or `a1-x86`) preset natively on the robot computer or copy `bin/wcet_report` and "
        "`bin/plot_wcet.py` over with the build tree's object folders, stop the controller, and run as root on an "
        "isolated CPU: `chrt -f 80 taskset -c 3 ./bin/wcet_report --out wcet-robot` (the stack bound and size "
        "figures need the build tree; instruction counts come from a run under qemu or the host report).\n";

  // ---- stdout ----
  std::printf("wcet_report: wrote %s/wcet-report.md and wcet-report.json\n", o.out.c_str());
  std::printf("%-14s %8s %9s %8s %8s %8s %8s %8s %6s %10s\n", "task", "budget", "samples", "median", "p99", "p99.9",
              "max", "pWCET", "over", "instr");
  for (const TaskReport& t : tasks) {
    std::printf("%-14s %8u %9zu %8.1f %8.1f %8.1f %8.1f %8.1f %6llu %10.0f\n", t.spec->name, t.spec->budget_us,
                t.all.samples, t.all.median_us, t.all.p99_us, t.all.p999_us, t.all.max_us, t.pwcet_us,
                static_cast<unsigned long long>(t.all.overruns), t.instructions);
  }
  for (const Frame& f : frames) {
    std::printf("frame %d: sum of maxima %.1f us, of bounds %.1f us, largest tick %.1f us (limit %u, tick %.0f)\n",
                f.index, f.sum_max_us, f.sum_bound_us, f.max_tick_us, loop::kFrameLimitUs, f.frame_us);
  }
  for (const SolverReport* s : {&s1, &s2}) {
    std::printf("stage %d: cap path %d of %d iterations, %.0f instructions; bound %.1f us = set-up %.1f + %d x %.2f "
                "+ end %.1f (schedule: %u + %d x %u)\n",
                s->stage, s->cap_path_iterations, s->cap, s->cap_path_instructions, s->bound_us, s->setup_us, s->cap,
                s->sweep.per_iteration_us, s->finish_us, s->schedule_setup_us, s->cap, s->schedule_iteration_us);
  }
  std::printf("late_fast_tasks %llu (%llu undisturbed); largest tick %.1f us (%.1f undisturbed); %llu ticks "
              "disturbed; load %s -> %s\n", static_cast<unsigned long long>(late_fast_tasks),
              static_cast<unsigned long long>(late_fast_tasks_clean), worst_tick, worst_clean_tick,
              static_cast<unsigned long long>(rec->switched_ticks), load_before.c_str(), load_after.c_str());
  std::printf("worst frame by bound %.1f us (%.1f with the 1 kHz rows at the first pass's pWCETs); over %zu passes, "
              "the ticks' repeat floor: largest tick %.1f us, late_fast_tasks %llu\n", worst_bound, worst_bound_one_pass,
              passes.size(), floor_ticks.max_tick_us, static_cast<unsigned long long>(late_fast_tasks_floor));
  return 0;
}
