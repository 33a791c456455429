// The Touch arm as a MuJoCo model (Debian's libmujoco-dev 2.2.2), built from tempo's parameter file: the
// independent reference of tests/test_mujoco_crosscheck.cpp and of bench/bench_plant.cpp. Header-only.
//
// MuJoCo's joints are (q1, q2, theta3) with theta3 = q3 - q2 the elbow angle RELATIVE to the upper arm (a
// kinematic tree has relative joints), while tempo uses OpenHaptics' absolute q3. With p = (q1, q2, theta3),
// q = A p with A = [[1,0,0],[0,1,0],[0,1,1]], so dq = A dp.
#pragma once

#include <mujoco/mujoco.h>

#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/version.h"
#include "robot/touch_model.h"

namespace tempo::mjref {

using robot::Mat3;
using robot::RobotParameters;
using robot::Vec3;

inline std::string ParameterFile() { return DataDir() + "/robots/touch.json"; }

// The plant truth as in the file.
inline RobotParameters FileParameters() { return robot::LoadRobotParameters(ParameterFile()); }

// The rotor of the absolute q3 (driven by a cable from the base) cannot be a MuJoCo armature on the relative
// elbow joint: 1/2 r3 dq3^2 = 1/2 r3 (dq2 + dtheta3)^2 couples two MuJoCo joints. For the bias and trajectory
// checks it is set to zero; it is a constant diagonal inertia, so it never enters the bias forces anyway.
// `frictionless` also removes friction and the penalty end stops (tests/test_plant.cpp's Frictionless()).
inline RobotParameters WithoutElbowRotor(bool frictionless) {
  nlohmann::json patch = {{"inertia", {{"rotor_kgm2", nullptr}}}};
  const RobotParameters file = FileParameters();
  patch["inertia"]["rotor_kgm2"] = {file.rotor_inertia_kgm2[0], file.rotor_inertia_kgm2[1], 0.0};
  if (frictionless) {
    patch["friction"] = {{"coulomb_Nm", {0, 0, 0}}, {"viscous_Nms_per_rad", {0, 0, 0}}};
    patch["joint_limits"] = {{"stiffness_Nm_per_rad", 0.0}, {"damping_Nms_per_rad", 0.0}};
  }
  return robot::LoadRobotParameters(ParameterFile(), &patch);
}

// MJCF of the arm. Base frame z up, gravity -z.
//  * turret: hinge about z (q1). Its angular velocity is always dq1 z, so only its z inertia enters the
//    dynamics; tempo models exactly that (turret_kgm2 about z). MuJoCo rejects principal inertias that
//    violate A + B >= C, so the turret gets a disc's (I/2, I/2, I): the x and y inertias are multiplied by a
//    zero angular velocity and contribute exactly nothing. Its (tiny) mass sits at the origin, on the axis
//    of q1 and on the hinge of q2, so it contributes neither kinetic energy nor a gravity torque: the
//    turret matches tempo's exactly, not merely to within a small tolerance.
//    Joint 1's armature is rotor[0].
//  * link 1: at the turret's origin, hinge axis (0,-1,0) so that positive q2 raises the arm; the link lies
//    along local +x, centre at com_fraction l1, diaginertia (axial, perp, perp). Armature rotor[1].
//  * link 2: at (l1, 0, 0) in link 1's frame, hinge axis (0,-1,0) for theta3; at theta3 = 0 the lower arm
//    points along link 1's local -z (q3 = q2); centre at (0, 0, -com_fraction l2), diaginertia
//    (perp, perp, axial); a site "tip" at (0, 0, -l2). No armature (see WithoutElbowRotor).
// No geoms (no contacts), no joint ranges, damping or friction loss.
inline std::string Mjcf(const RobotParameters& p) {
  const double turret_mass = 1e-9;
  const double c1 = p.link1.com_fraction * p.l1_m, c2 = p.link2.com_fraction * p.l2_m;
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model=\"touch\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option gravity=\"0 0 " << -p.gravity_mps2 << "\" timestep=\"1e-4\" integrator=\"RK4\"/>\n"
    << "  <worldbody>\n"
    << "    <body name=\"turret\" pos=\"0 0 0\">\n"
    << "      <joint name=\"q1\" type=\"hinge\" axis=\"0 0 1\" pos=\"0 0 0\" armature=\""
    << p.rotor_inertia_kgm2[0] << "\"/>\n"
    << "      <inertial pos=\"0 0 0\" mass=\"" << turret_mass << "\" diaginertia=\""
    << 0.5 * p.turret_inertia_kgm2 << " " << 0.5 * p.turret_inertia_kgm2 << " " << p.turret_inertia_kgm2
    << "\"/>\n"
    << "      <body name=\"link1\" pos=\"0 0 0\">\n"
    << "        <joint name=\"q2\" type=\"hinge\" axis=\"0 -1 0\" pos=\"0 0 0\" armature=\""
    << p.rotor_inertia_kgm2[1] << "\"/>\n"
    << "        <inertial pos=\"" << c1 << " 0 0\" mass=\"" << p.link1.mass_kg << "\" diaginertia=\""
    << p.link1.inertia_axial_kgm2 << " " << p.link1.inertia_perp_kgm2 << " " << p.link1.inertia_perp_kgm2
    << "\"/>\n"
    << "        <body name=\"link2\" pos=\"" << p.l1_m << " 0 0\">\n"
    << "          <joint name=\"theta3\" type=\"hinge\" axis=\"0 -1 0\" pos=\"0 0 0\" armature=\"0\"/>\n"
    << "          <inertial pos=\"0 0 " << -c2 << "\" mass=\"" << p.link2.mass_kg << "\" diaginertia=\""
    << p.link2.inertia_perp_kgm2 << " " << p.link2.inertia_perp_kgm2 << " " << p.link2.inertia_axial_kgm2
    << "\"/>\n"
    << "          <site name=\"tip\" pos=\"0 0 " << -p.l2_m << "\"/>\n"
    << "        </body>\n"
    << "      </body>\n"
    << "    </body>\n"
    << "  </worldbody>\n"
    << "</mujoco>\n";
  return x.str();
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// A MuJoCo model of the arm loaded from its MJCF through a virtual file system, with its data.
class MjArm {
 public:
  explicit MjArm(const RobotParameters& p) {
    const std::string xml = Mjcf(p);
    auto vfs = std::make_unique<mjVFS>();  // about 2 MB: not on the stack
    mj_defaultVFS(vfs.get());
    const char* name = "touch.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
      error_ = "mj_makeEmptyFileVFS failed";
      return;
    }
    const int index = mj_findFileVFS(vfs.get(), name);
    std::memcpy(vfs->filedata[index], xml.data(), xml.size());
    char error[1000] = "";
    model_.reset(mj_loadXML(name, vfs.get(), error, sizeof(error)));
    mj_deleteVFS(vfs.get());
    if (!model_) {
      error_ = std::string("mj_loadXML: ") + error + "\n" + xml;
      return;
    }
    data_.reset(mj_makeData(model_.get()));
    tip_site_ = mj_name2id(model_.get(), mjOBJ_SITE, "tip");
  }

  bool ok() const { return model_ && data_ && tip_site_ >= 0; }
  const std::string& error() const { return error_; }
  mjModel* m() const { return model_.get(); }
  mjData* d() const { return data_.get(); }

  void Set(const Vec3& p, const Vec3& dp) {
    for (int i = 0; i < 3; ++i) {
      data_->qpos[i] = p[i];
      data_->qvel[i] = dp[i];
    }
  }
  Vec3 Tip() const {
    const mjtNum* x = data_->site_xpos + 3 * tip_site_;
    return Vec3(x[0], x[1], x[2]);
  }
  Vec3 Qpos() const { return Vec3(data_->qpos[0], data_->qpos[1], data_->qpos[2]); }
  Mat3 FullM() const {
    mjtNum dense[9];
    mj_fullM(model_.get(), dense, data_->qM);
    Mat3 M;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) M(r, c) = dense[3 * r + c];
    return M;
  }
  Vec3 Bias() const { return Vec3(data_->qfrc_bias[0], data_->qfrc_bias[1], data_->qfrc_bias[2]); }

 private:
  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  int tip_site_ = -1;
  std::string error_;
};

// q = A p.
inline Mat3 AbsoluteFromRelative() {
  Mat3 A;
  A << 1, 0, 0,  //
      0, 1, 0,   //
      0, 1, 1;
  return A;
}

inline Vec3 ToMuJoCo(const Vec3& q) { return Vec3(q[0], q[1], q[2] - q[1]); }
inline Vec3 ToTempo(const Vec3& p) { return AbsoluteFromRelative() * p; }

}  // namespace tempo::mjref
