#include "handrig/contact_world/contact_world.hpp"

#include <ode/ode.h>

#include <array>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace handrig::contact_world {

namespace {

// dInitODE2 may not be called again before dCloseODE, but several worlds may live at once (tests,
// a bench running two plants): count the users and initialise/close on the first/last.
class OdeLibrary {
 public:
  OdeLibrary() {
    const std::lock_guard lock{mutex()};
    if (users()++ == 0 && dInitODE2(0) == 0) {
      --users();
      throw std::runtime_error{"ContactWorld: dInitODE2 failed"};
    }
  }
  ~OdeLibrary() {
    const std::lock_guard lock{mutex()};
    if (--users() == 0) dCloseODE();
  }
  OdeLibrary(const OdeLibrary&) = delete;
  OdeLibrary& operator=(const OdeLibrary&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& users() {
    static int n{0};
    return n;
  }
};

struct WorldDeleter {
  void operator()(dxWorld* w) const { dWorldDestroy(w); }
};
struct GeomDeleter {
  void operator()(dxGeom* g) const { dGeomDestroy(g); }
};
struct JointGroupDeleter {
  void operator()(dxJointGroup* g) const { dJointGroupDestroy(g); }
};
using WorldPtr = std::unique_ptr<dxWorld, WorldDeleter>;
using GeomPtr = std::unique_ptr<dxGeom, GeomDeleter>;
using JointGroupPtr = std::unique_ptr<dxJointGroup, JointGroupDeleter>;
// Bodies belong to their world and are destroyed with it.

Eigen::Vector3d to_eigen(const dReal* v) { return {v[0], v[1], v[2]}; }

kinematics::Mat3 rotation_of(dBodyID body) {
  const dReal* r{dBodyGetRotation(body)};  // 3x4, row-major
  kinematics::Mat3 m;
  m << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
  return m;
}

void set_rotation(dBodyID body, const kinematics::Mat3& m) {
  dMatrix3 r{};
  for (int row{0}; row < 3; ++row)
    for (int col{0}; col < 3; ++col) r[4 * row + col] = m(row, col);
  dBodySetRotation(body, r);
}

struct Fingertip {
  dBodyID body{nullptr};
  GeomPtr geom;
  kinematics::Se3 target{};
  bool enabled{true};
  ContactSample contact{};
  dJointFeedback feedback{};
  bool in_contact_this_substep{false};
  Eigen::Vector3d previous_friction_w{Eigen::Vector3d::Zero()};
};

}  // namespace

struct ContactWorld::Impl {
  OdeLibrary library;  // first member: initialised first, closed last
  ContactWorldConfig config{};
  double time{0.0};
  WorldPtr world;
  dBodyID object_body{nullptr};
  GeomPtr object_geom;
  JointGroupPtr contacts;
  std::vector<Fingertip> tips;

  void validate() const {
    const auto& c{config};
    if (!(c.object_radius_m > 0.0) || !(c.object_mass_kg > 0.0) || !(c.fingertip_radius_m > 0.0))
      throw std::invalid_argument{"ContactWorldConfig: radii and mass must be > 0"};
    if (c.substeps < 1) throw std::invalid_argument{"ContactWorldConfig: substeps must be >= 1"};
    if (!(c.surface.stiffness_n_per_m > 0.0) || !(c.surface.damping_n_s_per_m >= 0.0) ||
        !(c.surface.friction_coefficient >= 0.0))
      throw std::invalid_argument{"ContactSurfaceParams: k > 0, c >= 0, mu >= 0 required"};
    if (!(c.surface.torsion_friction_m >= 0.0) || !std::isfinite(c.surface.torsion_friction_m))
      throw std::invalid_argument{"ContactSurfaceParams: torsion_friction_m must be finite and >= 0"};
  }

  // The friction direction for the next solve (see FrictionModel::aligned_pyramid): the previous
  // friction force, else the tangential slip; zero if neither is defined.
  Eigen::Vector3d friction_direction(const Fingertip& tip, const Eigen::Vector3d& point,
                                     const Eigen::Vector3d& normal) const {
    Eigen::Vector3d t{tip.previous_friction_w - tip.previous_friction_w.dot(normal) * normal};
    if (t.norm() > 1e-9) return t.normalized();
    dVector3 v_obj{};
    dVector3 v_tip{};
    dBodyGetPointVel(object_body, point.x(), point.y(), point.z(), v_obj);
    dBodyGetPointVel(tip.body, point.x(), point.y(), point.z(), v_tip);
    const Eigen::Vector3d slip{to_eigen(v_obj) - to_eigen(v_tip)};
    t = slip - slip.dot(normal) * normal;
    if (t.norm() > 1e-9) return (-t).normalized();
    return Eigen::Vector3d::Zero();
  }

  void collide(Fingertip& tip, double h) {
    tip.in_contact_this_substep = false;
    if (!tip.enabled) return;
    dContact contact{};
    const int n{dCollide(object_geom.get(), tip.geom.get(), 1, &contact.geom,
                         static_cast<int>(sizeof(dContact)))};
    if (n <= 0) return;
    const ContactSurfaceParams& s{config.surface};
    const double hk{h * s.stiffness_n_per_m};
    contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    contact.surface.soft_erp = hk / (hk + s.damping_n_s_per_m);
    contact.surface.soft_cfm = 1.0 / (hk + s.damping_n_s_per_m);
    contact.surface.mu = s.friction_coefficient;
    const Eigen::Vector3d point{to_eigen(contact.geom.pos)};
    const Eigen::Vector3d normal{to_eigen(contact.geom.normal)};
    if (s.friction_model == FrictionModel::inscribed_pyramid) {
      contact.surface.mu = s.friction_coefficient / std::sqrt(2.0);
    } else if (s.friction_model == FrictionModel::aligned_pyramid) {
      const Eigen::Vector3d d{friction_direction(tip, point, normal)};
      if (d.squaredNorm() > 0.0) {
        contact.surface.mode |= dContactFDir1;
        contact.fdir1[0] = d.x();
        contact.fdir1[1] = d.y();
        contact.fdir1[2] = d.z();
      }
    }
    if (s.torsion_friction_m > 0.0) {
      // ODE's spinning friction needs its axis-dependent rows (dContactAxisDep, alias Mu2): the
      // two sliding rows keep one mu, the rolling rows get none (rho = rho2 = 0: a fingertip
      // rolls freely, as the paper's contacts do) and the spinning row rhoN, a bound on the
      // moment about the normal of rhoN times the normal force.
      contact.surface.mode |= dContactRolling | dContactAxisDep;
      contact.surface.mu2 = contact.surface.mu;
      contact.surface.rho = 0.0;
      contact.surface.rho2 = 0.0;
      contact.surface.rhoN = s.torsion_friction_m;
    }
    dJointID joint{dJointCreateContact(world.get(), contacts.get(), &contact)};
    dJointAttach(joint, object_body, tip.body);
    dJointSetFeedback(joint, &tip.feedback);
    tip.in_contact_this_substep = true;
    tip.contact.active = true;
    tip.contact.point_w_m = point;
    tip.contact.normal_w = normal;
    tip.contact.depth_m = contact.geom.depth;
  }
};

ContactWorld::ContactWorld(const ContactWorldConfig& config) : impl_{std::make_unique<Impl>()} {
  Impl& m{*impl_};
  m.config = config;
  m.validate();
  m.world.reset(dWorldCreate());
  dWorldID w{m.world.get()};
  dWorldSetGravity(w, 0.0, 0.0, -config.gravity_m_per_s2);
  // Global ERP/CFM apply to the friction rows of the contacts only (the normal rows use the
  // per-contact values): a small CFM keeps sticking friction stiff but the LCP well-posed.
  dWorldSetERP(w, 0.2);
  dWorldSetCFM(w, 1e-10);
  dWorldSetContactSurfaceLayer(w, 0.0);  // the spring starts at zero depth
  dWorldSetAutoDisableFlag(w, 0);        // a resting object must keep feeling its contacts
  dWorldSetDamping(w, 0.0, 0.0);

  m.object_body = dBodyCreate(w);
  dMass mass{};
  dMassSetSphereTotal(&mass, config.object_mass_kg, config.object_radius_m);  // solid sphere
  dBodySetMass(m.object_body, &mass);
  dBodySetGyroscopicMode(m.object_body, 1);
  m.object_geom.reset(dCreateSphere(nullptr, config.object_radius_m));
  dGeomSetBody(m.object_geom.get(), m.object_body);

  m.contacts.reset(dJointGroupCreate(0));
  m.tips.resize(config.fingertip_count);
  for (Fingertip& tip : m.tips) {
    tip.body = dBodyCreate(w);
    dBodySetKinematic(tip.body);
    tip.geom.reset(dCreateSphere(nullptr, config.fingertip_radius_m));
    dGeomSetBody(tip.geom.get(), tip.body);
    // Out of the way until placed.
    tip.target.translation = Eigen::Vector3d{0.0, 0.0, -1e3};
    dBodySetPosition(tip.body, 0.0, 0.0, -1e3);
  }
}

ContactWorld::~ContactWorld() {
  if (!impl_) return;
  // Geoms and the joint group go before the world; the library guard (first member) last.
  impl_->tips.clear();
  impl_->object_geom.reset();
  impl_->contacts.reset();
  impl_->world.reset();
}
ContactWorld::ContactWorld(ContactWorld&&) noexcept = default;
ContactWorld& ContactWorld::operator=(ContactWorld&&) noexcept = default;

const ContactWorldConfig& ContactWorld::config() const noexcept { return impl_->config; }

void ContactWorld::set_object_state(const RigidBodyState& s) {
  dBodyID b{impl_->object_body};
  dBodySetPosition(b, s.position_m.x(), s.position_m.y(), s.position_m.z());
  const Eigen::Quaterniond q{s.orientation.normalized()};
  const dQuaternion dq{q.w(), q.x(), q.y(), q.z()};
  dBodySetQuaternion(b, dq);
  dBodySetLinearVel(b, s.linear_velocity_m_per_s.x(), s.linear_velocity_m_per_s.y(),
                    s.linear_velocity_m_per_s.z());
  dBodySetAngularVel(b, s.angular_velocity_rad_per_s.x(), s.angular_velocity_rad_per_s.y(),
                     s.angular_velocity_rad_per_s.z());
}

RigidBodyState ContactWorld::object_state() const {
  dBodyID b{impl_->object_body};
  const dReal* q{dBodyGetQuaternion(b)};
  RigidBodyState s{};
  s.position_m = to_eigen(dBodyGetPosition(b));
  s.orientation = Eigen::Quaterniond{q[0], q[1], q[2], q[3]};
  s.linear_velocity_m_per_s = to_eigen(dBodyGetLinearVel(b));
  s.angular_velocity_rad_per_s = to_eigen(dBodyGetAngularVel(b));
  return s;
}

void ContactWorld::set_fingertip_pose(std::size_t i, const kinematics::Se3& pose_w) {
  Fingertip& tip{impl_->tips.at(i)};
  tip.target = pose_w;
  dBodySetPosition(tip.body, pose_w.translation.x(), pose_w.translation.y(), pose_w.translation.z());
  set_rotation(tip.body, pose_w.rotation);
  dBodySetLinearVel(tip.body, 0.0, 0.0, 0.0);
  dBodySetAngularVel(tip.body, 0.0, 0.0, 0.0);
  // Forget the last contact, whose friction direction would otherwise steer the next one.
  tip.previous_friction_w.setZero();
  tip.contact = ContactSample{};
}

void ContactWorld::set_fingertip_target(std::size_t i, const kinematics::Se3& pose_w) {
  impl_->tips.at(i).target = pose_w;
}

void ContactWorld::set_fingertip_enabled(std::size_t i, bool enabled) {
  Fingertip& tip{impl_->tips.at(i)};
  tip.enabled = enabled;
  if (enabled) {
    dGeomEnable(tip.geom.get());
  } else {
    dGeomDisable(tip.geom.get());
    tip.contact = ContactSample{};
  }
}

kinematics::Se3 ContactWorld::fingertip_pose(std::size_t i) const {
  const Fingertip& tip{impl_->tips.at(i)};
  return {rotation_of(tip.body), to_eigen(dBodyGetPosition(tip.body))};
}

StepStatus ContactWorld::step(double dt_s) noexcept {
  Impl& m{*impl_};
  if (!(dt_s > 0.0)) return StepStatus::invalid_argument;
  const double h{dt_s / m.config.substeps};
  // Kinematic fingertips: constant twist from the current pose to the target over dt.
  for (Fingertip& tip : m.tips) {
    const kinematics::Mat3 r_now{rotation_of(tip.body)};
    const Eigen::Vector3d v{(tip.target.translation - to_eigen(dBodyGetPosition(tip.body))) / dt_s};
    const Eigen::Vector3d w{kinematics::log_so3(tip.target.rotation * r_now.transpose()) / dt_s};
    dBodySetLinearVel(tip.body, v.x(), v.y(), v.z());
    dBodySetAngularVel(tip.body, w.x(), w.y(), w.z());
    tip.contact.active = false;
    tip.contact.force_on_object_w_n.setZero();
  }
  const double share{1.0 / m.config.substeps};
  for (int s{0}; s < m.config.substeps; ++s) {
    for (Fingertip& tip : m.tips) m.collide(tip, h);
    dWorldStep(m.world.get(), h);
    for (Fingertip& tip : m.tips) {
      if (!tip.in_contact_this_substep) continue;
      const Eigen::Vector3d f{to_eigen(tip.feedback.f1)};
      tip.contact.force_on_object_w_n += share * f;
      const Eigen::Vector3d& n{tip.contact.normal_w};
      tip.previous_friction_w = f - f.dot(n) * n;
    }
    for (Fingertip& tip : m.tips)
      if (!tip.in_contact_this_substep) tip.previous_friction_w.setZero();
    dJointGroupEmpty(m.contacts.get());
  }
  // Remove the drift of integrating the rotation: the fingertip is exactly where the joints put it.
  for (Fingertip& tip : m.tips) {
    const Eigen::Vector3d& p{tip.target.translation};
    dBodySetPosition(tip.body, p.x(), p.y(), p.z());
    set_rotation(tip.body, tip.target.rotation);
  }
  m.time += dt_s;
  return StepStatus::ok;
}

double ContactWorld::time_s() const noexcept { return impl_->time; }

const ContactSample& ContactWorld::contact(std::size_t i) const { return impl_->tips.at(i).contact; }

}  // namespace handrig::contact_world
