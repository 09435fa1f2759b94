// sinew: Pinocchio's algorithms evaluated over casadi::SX, returned as serialized casadi Functions.
//
// Python builds a numeric pinocchio.Model from a model file and passes it here as plain arrays
// (joint kinds, parents, placements, axes, inertias, frames). This file rebuilds the same model
// over double, casts it to casadi::SX and records each algorithm as a casadi::Function.
// No Pinocchio or Boost library is linked: Pinocchio's SX support is header-only.
#include <pinocchio/autodiff/casadi.hpp>
#if __has_include(<pinocchio/multibody.hpp>)
#include <pinocchio/multibody.hpp>
#else
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#endif
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
using casadi::SX;

namespace {

using Model = pinocchio::Model;
using ADScalar = SX;
using ADModel = pinocchio::ModelTpl<ADScalar>;
using ADData = pinocchio::DataTpl<ADScalar>;
using ADVector = ADModel::VectorXs;

// One joint as sent from Python: kind in {RX,RY,RZ,PX,PY,PZ,RU,PU}; RU/PU use `axis`.
struct JointArrays {
  std::string name;
  std::string kind;
  int parent;                      // pinocchio joint index of the parent (0 = universe)
  std::vector<double> placement;   // 4x4 row-major, joint frame in parent joint frame
  std::vector<double> axis;        // 3, for RU / PU
  double mass;
  std::vector<double> lever;       // 3, centre of mass in joint frame
  std::vector<double> inertia;     // 3x3 row-major, about the centre of mass, joint-frame axes
  double armature;
};

struct FrameArrays {
  std::string name;
  int parent_joint;
  std::vector<double> placement;   // 4x4 row-major, in parent joint frame
};

pinocchio::SE3 se3_from(const std::vector<double>& m) {
  if (m.size() != 16) throw std::invalid_argument("placement must have 16 entries (4x4 row-major)");
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = m[4 * i + j];
    p(i) = m[4 * i + 3];
  }
  return pinocchio::SE3(R, p);
}

Eigen::Vector3d vec3(const std::vector<double>& v, const char* what) {
  if (v.size() != 3) throw std::invalid_argument(std::string(what) + " must have 3 entries");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Model build_model(const std::vector<JointArrays>& joints, const std::vector<FrameArrays>& frames,
                  const std::vector<double>& gravity) {
  Model model;
  model.gravity.linear(vec3(gravity, "gravity"));
  for (const auto& j : joints) {
    const pinocchio::SE3 M = se3_from(j.placement);
    pinocchio::JointIndex id;
    if (j.kind == "RX") id = model.addJoint(j.parent, pinocchio::JointModelRX(), M, j.name);
    else if (j.kind == "RY") id = model.addJoint(j.parent, pinocchio::JointModelRY(), M, j.name);
    else if (j.kind == "RZ") id = model.addJoint(j.parent, pinocchio::JointModelRZ(), M, j.name);
    else if (j.kind == "PX") id = model.addJoint(j.parent, pinocchio::JointModelPX(), M, j.name);
    else if (j.kind == "PY") id = model.addJoint(j.parent, pinocchio::JointModelPY(), M, j.name);
    else if (j.kind == "PZ") id = model.addJoint(j.parent, pinocchio::JointModelPZ(), M, j.name);
    else if (j.kind == "RU")
      id = model.addJoint(j.parent, pinocchio::JointModelRevoluteUnaligned(vec3(j.axis, "axis")), M, j.name);
    else if (j.kind == "PU")
      id = model.addJoint(j.parent, pinocchio::JointModelPrismaticUnaligned(vec3(j.axis, "axis")), M, j.name);
    else throw std::invalid_argument("unsupported joint kind '" + j.kind + "' for joint " + j.name);
    Eigen::Matrix3d I;
    if (j.inertia.size() != 9) throw std::invalid_argument("inertia must have 9 entries");
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) I(r, c) = j.inertia[3 * r + c];
    model.appendBodyToJoint(id, pinocchio::Inertia(j.mass, vec3(j.lever, "lever"), I),
                            pinocchio::SE3::Identity());
    model.armature[model.joints[id].idx_v()] = j.armature;
  }
  for (const auto& f : frames) {
    model.addFrame(pinocchio::Frame(f.name, f.parent_joint, se3_from(f.placement), pinocchio::OP_FRAME));
  }
  Model::Data check_data(model);
  if (!model.check(check_data)) throw std::invalid_argument("pinocchio model check failed (joint order must be depth-first)");
  return model;
}

// Copy an Eigen SX matrix into a casadi SX matrix.
template <typename Derived>
SX to_sx(const Eigen::MatrixBase<Derived>& m) {
  SX out(m.rows(), m.cols());
  pinocchio::casadi::copy(m, out);
  return out;
}

ADVector sym_vec(const SX& s) {
  ADVector v(s.size1());
  for (casadi_int i = 0; i < s.size1(); ++i) v[i] = s(i);
  return v;
}

// External wrenches: a 6 x (njoints-1) SX matrix, column k acts on joint k+1's body,
// expressed in world axes about the world origin as [force; moment]. Converted to each joint's
// local frame, as pinocchio's rnea/aba expect.
pinocchio::container::aligned_vector<ADData::Force> local_forces(const ADModel& model, const ADData& data,
                                                                 const SX& W) {
  pinocchio::container::aligned_vector<ADData::Force> fext(model.njoints, ADData::Force::Zero());
  for (int k = 1; k < model.njoints; ++k) {
    ADData::Force fw;
    for (int r = 0; r < 3; ++r) {
      fw.linear()[r] = W(r, k - 1);
      fw.angular()[r] = W(r + 3, k - 1);
    }
    fext[k] = data.oMi[k].actInv(fw);
  }
  return fext;
}

std::string serialize(const casadi::Function& f) { return f.serialize(); }

std::map<std::string, std::string> build_functions(const std::vector<JointArrays>& joints,
                                                   const std::vector<FrameArrays>& frames,
                                                   const std::vector<double>& gravity) {
  const Model model = build_model(joints, frames, gravity);
  const ADModel ad = model.cast<ADScalar>();
  ADData data(ad);
  const casadi_int nq = model.nq, nv = model.nv, nb = model.njoints - 1;
  const casadi_int nf = static_cast<casadi_int>(frames.size());
  const SX q = SX::sym("q", nq), v = SX::sym("v", nv), a = SX::sym("a", nv), tau = SX::sym("tau", nv);
  const SX W = SX::sym("wrench", 6, nb);
  const ADVector qe = sym_vec(q), ve = sym_vec(v), ae = sym_vec(a), taue = sym_vec(tau);
  std::map<std::string, std::string> out;

  pinocchio::forwardKinematics(ad, data, qe);
  {
    auto fext = local_forces(ad, data, W);
    pinocchio::rnea(ad, data, qe, ve, ae, fext);
    out["rnea"] = serialize(casadi::Function("rnea", {q, v, a, W}, {to_sx(data.tau)},
                                             {"q", "v", "a", "wrench"}, {"tau"}));
  }
  {
    ADData d2(ad);
    pinocchio::forwardKinematics(ad, d2, qe);
    auto fext = local_forces(ad, d2, W);
    pinocchio::aba(ad, d2, qe, ve, taue, fext, pinocchio::Convention::WORLD);
    out["aba"] = serialize(casadi::Function("aba", {q, v, tau, W}, {to_sx(d2.ddq)},
                                            {"q", "v", "tau", "wrench"}, {"a"}));
  }
  {
    ADData d3(ad);
    pinocchio::crba(ad, d3, qe, pinocchio::Convention::WORLD);
    ADData::MatrixXs M = d3.M;
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    out["crba"] = serialize(casadi::Function("crba", {q}, {to_sx(M)}, {"q"}, {"M"}));
    pinocchio::nonLinearEffects(ad, d3, qe, ve);
    out["nle"] = serialize(casadi::Function("nle", {q, v}, {to_sx(d3.nle)}, {"q", "v"}, {"nle"}));
    pinocchio::computeGeneralizedGravity(ad, d3, qe);
    out["gravity"] = serialize(casadi::Function("gravity", {q}, {to_sx(d3.g)}, {"q"}, {"g"}));
  }
  {
    ADData d4(ad);
    pinocchio::forwardKinematics(ad, d4, qe, ve);
    pinocchio::updateFramePlacements(ad, d4);
    SX pos(3, nf), rot(3, 3 * nf), vlin(3, nf), omega(3, nf);
    for (casadi_int k = 0; k < nf; ++k) {
      const auto fid = ad.getFrameId(frames[k].name);
      const auto& oMf = d4.oMf[fid];
      const auto vel = pinocchio::getFrameVelocity(ad, d4, fid, pinocchio::LOCAL_WORLD_ALIGNED);
      for (int r = 0; r < 3; ++r) {
        pos(r, k) = oMf.translation()[r];
        vlin(r, k) = vel.linear()[r];
        omega(r, k) = vel.angular()[r];
        for (int c = 0; c < 3; ++c) rot(r, 3 * k + c) = oMf.rotation()(r, c);
      }
    }
    out["frames"] = serialize(casadi::Function("frames", {q, v}, {pos, rot, vlin, omega}, {"q", "v"},
                                               {"position", "rotation", "linear_velocity", "angular_velocity"}));
    ADData d5(ad);
    pinocchio::computeJointJacobians(ad, d5, qe);
    pinocchio::updateFramePlacements(ad, d5);
    SX jac(6, nv * nf);
    for (casadi_int k = 0; k < nf; ++k) {
      ADData::Matrix6x J = ADData::Matrix6x::Zero(6, nv);
      pinocchio::getFrameJacobian(ad, d5, ad.getFrameId(frames[k].name), pinocchio::LOCAL_WORLD_ALIGNED, J);
      for (int r = 0; r < 6; ++r)
        for (casadi_int c = 0; c < nv; ++c) jac(r, k * nv + c) = J(r, c);
    }
    out["jacobians"] = serialize(casadi::Function("jacobians", {q}, {jac}, {"q"}, {"J"}));
  }
  {
    ADData d6(ad);
    pinocchio::centerOfMass(ad, d6, qe, ve);
    out["com"] = serialize(casadi::Function("com", {q, v}, {to_sx(d6.com[0]), to_sx(d6.vcom[0])},
                                            {"q", "v"}, {"position", "velocity"}));
    ADData d7(ad);
    const ADScalar ke = pinocchio::computeKineticEnergy(ad, d7, qe, ve);
    const ADScalar pe = pinocchio::computePotentialEnergy(ad, d7, qe);
    out["energy"] = serialize(casadi::Function("energy", {q, v}, {ke, pe}, {"q", "v"}, {"kinetic", "potential"}));
    // tau = Y(q, v, a) pi with pi the 10 dynamic parameters of each joint's inertia
    // (model.inertias[i].toDynamicParameters()): exact derivatives w.r.t. masses and inertias.
    ADData d8(ad);
    pinocchio::computeJointTorqueRegressor(ad, d8, qe, ve, ae);
    out["regressor"] = serialize(casadi::Function("regressor", {q, v, a}, {to_sx(d8.jointTorqueRegressor)},
                                                  {"q", "v", "a"}, {"Y"}));
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_pincas, m) {
  m.doc() = "Pinocchio algorithms over casadi::SX, returned as serialized casadi Functions";
  py::class_<JointArrays>(m, "JointArrays")
      .def(py::init<>())
      .def_readwrite("name", &JointArrays::name)
      .def_readwrite("kind", &JointArrays::kind)
      .def_readwrite("parent", &JointArrays::parent)
      .def_readwrite("placement", &JointArrays::placement)
      .def_readwrite("axis", &JointArrays::axis)
      .def_readwrite("mass", &JointArrays::mass)
      .def_readwrite("lever", &JointArrays::lever)
      .def_readwrite("inertia", &JointArrays::inertia)
      .def_readwrite("armature", &JointArrays::armature);
  py::class_<FrameArrays>(m, "FrameArrays")
      .def(py::init<>())
      .def_readwrite("name", &FrameArrays::name)
      .def_readwrite("parent_joint", &FrameArrays::parent_joint)
      .def_readwrite("placement", &FrameArrays::placement);
  m.def("build_functions", &build_functions, py::arg("joints"), py::arg("frames"), py::arg("gravity"),
        "Build rnea, aba, crba, nle, gravity, frames, jacobians, com, energy and regressor as serialized "
        "casadi Functions over casadi::SX.");
}
