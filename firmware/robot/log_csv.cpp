#include "firmware/robot/log_csv.hpp"

#include <cstdio>

#include "firmware/loop/supervisor.hpp"

namespace locopush::robot {

namespace {

// Appends printf output to a fixed buffer; `ok` turns false once anything did not fit.
struct Out {
  char* p;
  std::size_t size;
  std::size_t len = 0;
  bool ok = true;

  template <class... Args>
  void put(const char* format, Args... args) {
    if (!ok) return;
    const int n = std::snprintf(p + len, size - len, format, args...);
    if (n < 0 || static_cast<std::size_t>(n) >= size - len) {
      ok = false;
      return;
    }
    len += static_cast<std::size_t>(n);
  }
  void text(const char* s) { put("%s", s); }
  void floats(const float* v, int n, const char* format) {
    for (int i = 0; i < n; ++i) put(format, static_cast<double>(v[i]));
  }
  void status(std::uint8_t s) {  // 255: the stage did not run this tick
    if (s == 255) {
      text(",");
    } else {
      put("%u,", static_cast<unsigned>(s));
    }
  }
  std::size_t end() {
    if (!ok || size == 0) {
      if (size > 0) p[0] = '\0';
      return 0;
    }
    return len;
  }
};

constexpr const char* kLegs[4] = {"fr", "fl", "rr", "rl"};

}  // namespace

std::size_t format_log_csv_header(char* out, std::size_t size) {
  Out o{out, size};
  o.put("%s",
        "t_s,mode,fault,contacts,head_on_face,face,"
        "robot_x,robot_y,robot_z,robot_roll,robot_pitch,robot_yaw,robot_vx,robot_vy,robot_vz,"
        "robot_ref_x,robot_ref_y,robot_ref_z,"
        "box_x,box_y,box_yaw,box_vx,box_vy,box_yaw_rate,"
        "ref_x,ref_y,ref_yaw,ref_speed,f_c,d,");
  for (const char* l : kLegs) o.put("grf_%s_x,grf_%s_y,grf_%s_z,", l, l, l);
  o.put("%s",
        "stage1_status,stage1_iter,stage1_us,stage2_status,stage2_iter,stage2_us,plan_age_ms,"
        "est_box_mass,est_box_mu,est_box_conf,push_fx,push_fy,box_tilt,"
        "true_box_x,true_box_y,true_box_yaw,true_box_vx,true_box_vy,"
        "true_trunk_x,true_trunk_y,true_trunk_z,true_trunk_yaw,true_tilt,"
        "head_active,head_face,head_d,head_force,collision,fell\n");
  return o.end();
}

std::size_t format_log_csv_row(const loop::LogRow& w, char* out, std::size_t size) {
  Out o{out, size};
  o.put("%.3f,%s,%s,%u,%u,", static_cast<double>(w.t_us) * 1e-6, loop::to_string(static_cast<loop::Mode>(w.mode)),
        w.has_fault ? loop::to_string(static_cast<loop::Fault>(w.fault)) : "", static_cast<unsigned>(w.contacts),
        static_cast<unsigned>(w.head_on_face));
  o.put("%u,", static_cast<unsigned>(w.face));
  o.floats(w.robot_p, 3, "%.5g,");
  o.floats(w.robot_rpy, 3, "%.5g,");
  o.floats(w.robot_v, 3, "%.5g,");
  o.floats(w.robot_ref_p, 3, "%.5g,");
  const float box[6] = {w.box_x, w.box_y, w.box_yaw, w.box_vx, w.box_vy, w.box_yaw_rate};
  o.floats(box, 6, "%.5g,");
  const float ref[6] = {w.ref_x, w.ref_y, w.ref_yaw, w.ref_speed, w.f_c, w.d};
  o.floats(ref, 6, "%.5g,");
  o.floats(w.grf, 12, "%.4g,");
  o.status(w.stage1_status);
  o.put("%u,%.4g,", static_cast<unsigned>(w.stage1_iterations), static_cast<double>(w.stage1_us));
  o.status(w.stage2_status);
  o.put("%u,%.4g,", static_cast<unsigned>(w.stage2_iterations), static_cast<double>(w.stage2_us));
  o.put("%.4g,", static_cast<double>(w.plan_age_ms));
  o.put("%.4g,%.4g,%.3g,", static_cast<double>(w.est_box_mass), static_cast<double>(w.est_box_mu),
        static_cast<double>(w.est_box_confidence));
  o.floats(w.push_force, 2, "%.4g,");
  o.put("%.4g,", static_cast<double>(w.box_tilt));
  // The ground-truth columns: kLogCsvTruthColumns empty fields.
  for (int i = 1; i < kLogCsvTruthColumns; ++i) o.text(",");
  o.text("\n");
  return o.end();
}

}  // namespace locopush::robot
