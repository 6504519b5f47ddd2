#include "firmware/loop/firmware.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/control/stand_up.hpp"
#include "firmware/loop/log_row.hpp"
#include "firmware/model/leg_kinematics.hpp"

namespace locopush::loop {

namespace {

constexpr double kTick_s = kTickUs * 1e-6;
constexpr int kMaxMocapPerTick = 8;

bool finite_joint(const hal::JointState& j) {
  return std::isfinite(j.q) && std::isfinite(j.dq) && std::isfinite(j.tau);
}

StageLog stage_log(bool ran, const mpc::QpResult& qp, float us) {
  return ran ? StageLog{static_cast<std::uint8_t>(qp.status), static_cast<std::uint8_t>(qp.iterations), us}
             : StageLog{255, 0, us};
}

}  // namespace

template <class S1, class S2>
Firmware<S1, S2>::Firmware(hal::MotorBus& motors, hal::ImuSource& imu, hal::MocapSource& mocap, hal::Clock& clock)
    : motors_(motors), imu_(imu), mocap_(mocap), clock_(clock) {}

template <class S1, class S2>
ConfigStatus Firmware<S1, S2>::configure(const FirmwareConfig& config, const control::Path& path) {
  const ConfigStatus checked = check(config, path.size());
  if (checked != ConfigStatus::Ok) return checked;
  if (!control::stand_pose_joints(config.robot.stand_height_m, stand_q_)) return ConfigStatus::BadParams;
  if (gait_.configure(config.gait) != control::GaitStatus::Ok) return ConfigStatus::BadGait;
  config_ = config;
  config_.stage1.dt_s = config_.stage2.dt_s = config.mpc_dt_s;
  robot_estimator_.configure(config.estimator);
  box_estimator_.configure(config.estimator);
  const double mocap_sigma_m = config.estimator.mocap_pos_sigma_m;
  if (!box_learning_.configure(config.box_learning, config.box, mocap_sigma_m)) return ConfigStatus::BadParams;
  legs_.configure(config.legs);
  SupervisorParams sp = config.supervisor;
  sp.lower_push_after_tip = sp.lower_push_after_tip && config.robot.low_push_height_m != 0.0;
  supervisor_.configure(sp);
  mpc_.configure(config_, path);
  return ConfigStatus::Ok;
}

template <class S1, class S2>
void Firmware<S1, S2>::tick() {
  now_us_ = clock_.now_us();
  const std::uint32_t frame = tick_ % kHyperperiodTicks;
  for (const TaskSpec& t : kSchedule) {
    if (!runs_in(t, frame)) continue;
    const std::int64_t start = cpu_now_ns();
    if (probe_) {
      probe_->run_task(t.id, &Firmware::run_thunk, this);
    } else {
      run(t.id);
    }
    const std::int64_t ns = std::max<std::int64_t>(cpu_now_ns() - start, 0);
    const std::uint32_t us = static_cast<std::uint32_t>((ns + 500) / 1000);
    TaskStats& st = stats_[static_cast<int>(t.id)];
    st.record(us, task_budget_us(t, frame));
    st.last_ns = ns;
    task_us_[static_cast<int>(t.id)] = static_cast<float>(ns * 1e-3);
    flags_.overrun = flags_.overrun || us > task_budget_us(t, frame);
  }
  // Stage 2's whole solve time: its slices over the period.
  stage2_slices_us_ += task_us_[static_cast<int>(TaskId::Stage2)];
  if (frame + 1 == kMpcPeriodTicks) {
    stage2_solve_us_ = stage2_slices_us_;
    stage2_slices_us_ = 0.0f;
  }
  ++tick_;
}

template <class S1, class S2>
void Firmware<S1, S2>::run(TaskId id) {
  switch (id) {
    case TaskId::ReadInputs: read_inputs(); break;
    case TaskId::Estimate: estimate(); break;
    case TaskId::Safety: safety(); break;
    case TaskId::LegControl: leg_control(); break;
    case TaskId::WriteMotors: write_motors(); break;
    case TaskId::Log: write_log(); break;
    case TaskId::Stage1: stage1(); break;
    case TaskId::Stage2: mpc_.run_stage2(tick_ % kMpcPeriodTicks); break;
  }
}

template <class S1, class S2>
void Firmware<S1, S2>::read_inputs() {
  hal::MotorStates fresh = joints_;
  flags_.bus_status = motors_.receive(fresh);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    if (finite_joint(fresh.joint[j])) {
      joints_.joint[j] = fresh.joint[j];
    } else {
      ++counters_.motor_states_rejected;  // keep the last good reading; its stamp ages
    }
  }
  hal::ImuSample imu;
  flags_.imu_status = imu_.read(imu);
  if (flags_.imu_status == hal::Status::Ok && robot_estimator_.on_imu(imu) != estimation::SampleStatus::Accepted) {
    ++counters_.imu_rejected;
  }
  hal::MocapPose pose;
  for (int i = 0; i < kMaxMocapPerTick && mocap_.read(pose) == hal::Status::Ok; ++i) {
    const bool robot = pose.body == hal::MocapBody::Robot;
    const estimation::SampleStatus s = robot ? robot_estimator_.on_mocap(pose) : box_estimator_.on_mocap(pose);
    if (s != estimation::SampleStatus::Accepted) ++counters_.mocap_rejected;
    if (s == estimation::SampleStatus::Accepted && !robot) {
      box_learning_.on_box_sample(pose, box_estimator_.jumped_at_us() == pose.arrival_us);
    }
  }
}

template <class S1, class S2>
void Firmware<S1, S2>::estimate() {
  robot_ = robot_estimator_.estimate(now_us_);
  box_ = box_estimator_.estimate(now_us_);
  gait_.advance(kTick_s);
  tilt_rad_ = std::acos(std::clamp(robot_.R_world_body(2, 2), -1.0, 1.0));
  push_ = mpc_.observe(now_us_, supervisor_.mode(), robot_, box_, tilt_rad_);
  box_learning_.on_tick(now_us_, supervisor_.mode() == Mode::Push, joints_, gait_, robot_, box_, push_.head,
                        mpc_.pushed_box().d_max_m(), config_.robot.mass_kg);
}

template <class S1, class S2>
void Firmware<S1, S2>::safety() {
  // An overrun of any row since the last safety row counts once, here: the rows after this one
  // (leg control, motors, log, the solvers' slices) overran in the previous tick.
  supervisor_.update(supervisor_input(now_us_, robot_, box_, joint_health(joints_, now_us_), tilt_rad_, push_,
                                      mpc_.take_outcome(), flags_));
  flags_.overrun = false;
  if (supervisor_.push_lowered()) mpc_.lower_push();
  if (supervisor_.entered()) {
    apply_entry_actions(entry_actions(supervisor_.previous_mode(), supervisor_.mode(),
                                      robot_.velocity_mps.head<2>().norm() > kHoldStandSpeed_mps, supervisor_.last_fault()));
  }
}

template <class S1, class S2>
void Firmware<S1, S2>::apply_entry_actions(const EntryActions& a) {
  if (a.capture_stand_start) {
    for (int j = 0; j < hal::kNumJoints; ++j) stand_start_q_[j] = joints_.joint[j].q;
  }
  if (a.hold_here) mpc_.hold_where_it_stops(robot_, a.release_box ? kBoxRelease_m : 0.0);
  if (a.stand_gait) gait_.request(control::GaitType::Stand);
  if (a.trot_gait) gait_.request(control::GaitType::Trot);
  if (a.choose_face && box_.valid) mpc_.choose_face(planar(box_));
  if (a.restart_reference && box_.valid) mpc_.restart_reference(planar(box_));
  if (a.reset_stage1) mpc_.reset_stage1();
}

template <class S1, class S2>
void Firmware<S1, S2>::leg_control() {
  const Mode m = supervisor_.mode();
  flags_.leg_control_failed = false;
  if (m == Mode::Boot || m == Mode::WaitSensors || m == Mode::Damping) {
    legs_.damping(joints_, commands_);
  } else if (m == Mode::StandUp) {
    const double t = static_cast<double>(now_us_ - supervisor_.mode_since_us()) /
                     static_cast<double>(config_.supervisor.stand_up_us);
    control::stand_up_commands(stand_start_q_, stand_q_, t, joints_,
                               {config_.stand_kp, config_.stand_kd, config_.legs.tau_max_Nm}, commands_);
  } else {
    const control::LegControlInput in = leg_control_input<N>(robot_, joints_, gait_, mpc_.released());
    if (legs_.compute(in, commands_) == control::LegControlStatus::BadInput) {
      flags_.leg_control_failed = true;  // compute() gave a damping set; the supervisor damps from the next tick
      ++counters_.leg_control_rejected;
    }
  }
}

template <class S1, class S2>
void Firmware<S1, S2>::write_motors() {
  flags_.output_nonfinite = !hal::commands_are_finite(commands_);
  if (flags_.output_nonfinite) {
    ++counters_.nonfinite_outputs;
    legs_.damping(joints_, commands_);
  }
  const hal::Status st = motors_.send(commands_);
  // A full queue drops frames (the reply timeout notices); a refusal is a fault.
  flags_.command_refused = st == hal::Status::InvalidCommand || st == hal::Status::DeviceError || st == hal::Status::Closed;
  if (st != hal::Status::Ok) ++counters_.commands_refused;
}

template <class S1, class S2>
void Firmware<S1, S2>::write_log() {
  const ReleasedPlan<N>& plan = mpc_.released();
  // Solver rows run after this one: stage 1 is logged the tick after it ran, stage 2 when its plan is first used.
  const std::uint32_t frame = tick_ % kMpcPeriodTicks;
  const bool s1 = frame == 1 && mpc_.stage1_ran() && config_.controller == ControllerKind::Hmpc;
  const bool s2 = frame == 0 && mpc_.stage2_ended();
  const control::BoxPlanner<N>& planner = mpc_.planner();
  const LogRow r = make_log_row<N>(
      now_us_, supervisor_, gait_, push_.head, robot_, box_, planner.reference_now(), planner.reference_speed(), plan,
      stage_log(s1, mpc_.contact_plan().qp, s1 ? task_us_[static_cast<int>(TaskId::Stage1)] : 0.0f),
      stage_log(s2, mpc_.stage2_result(), s2 ? stage2_solve_us_ : 0.0f), commands_, mpc_.face(),
      box_learning_.estimate(), box_learning_.push_force_N());
  if (!log_.push(r)) ++counters_.log_dropped;
}

template <class S1, class S2>
void Firmware<S1, S2>::stage1() {
  if (config_.box_estimation) mpc_.use_box_estimate(box_learning_.estimate());
  mpc_.run_stage1(
      make_snapshot(supervisor_.mode(), now_us_, robot_, box_, mpc_.face(), push_.head, joints_, supervisor_.plan_fallbacks()),
      gait_);
}

template class Firmware<control::Stage1Qp, control::Stage2Qp>;

}  // namespace locopush::loop
