// Bullet wrapper (the only file that includes Bullet). See bullet_world.h.
//
// Why a subclass: btDiscreteDynamicsWorld::stepSimulation runs, per step, AABB updates,
// broadphase pair search, narrowphase, island building (union-find + sort over all bodies)
// and activation bookkeeping. With collision group/mask 0 and no constraints all of that
// produces nothing, yet it costs more than the integration itself for thousands of bodies.
// fixed_step() keeps Bullet's own integration path and drops only the empty stages:
//   applyGravity -> [gyroscopic rate update, see Gyroscopic] -> constraint solver over all
//   bodies (integrates forces and torques into velocities; adds Bullet's own implicit
//   gyroscopic impulse in bullet_implicit_body mode) -> integrateTransforms -> clearForces.
#include "physics/bullet_world.h"

#include <btBulletDynamicsCommon.h>

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace gear::physics {

namespace {

// Bullet's implicit gyroscopic step solves a 3x3 system with solve33(), which treats any
// determinant below FLT_EPSILON as singular and then returns ~0: for a drone (J ~ 1e-4 kg·m²,
// det ~ 1e-10) the gyroscopic term silently vanishes. Each body is therefore stored in
// Bullet with mass, inertia, force and torque multiplied by a power of two s (so J_min·s is
// in [1, 2)): accelerations are unchanged, and the scaling is exact in binary floating point.
float unit_scale(const Eigen::Vector3d& inertia_kgm2) {
  const int e = static_cast<int>(std::ceil(-std::log2(inertia_kgm2.minCoeff())));
  return std::ldexp(1.0f, e);
}

// torque-free body-rate update J w' = exp(-dt [w']x) J w (Euler-Poincaré, Lie-group form):
// with Bullet's exponential-map rotation R' = R exp(dt [w']x) it keeps R J w constant.
// Rotating L by -|w| dt about w / |w| (Rodrigues) is written with the even functions of
// theta = |w| dt, sinc(theta) and (1 - cos theta) / theta^2, so no square root, division or
// sin/cos is needed: both are Taylor series in a = theta^2, whose first left-out term is
// below 1e-18 for theta <= kSeriesMaxTheta (double rounding is 1.1e-16). Above it (a body
// spinning at over 200 rad/s, 1 ms substeps) the closed form is used.
constexpr double kSeriesMaxTheta = 0.2;

// L rotated by -theta about w, theta = |w| dt
Eigen::Vector3d rotate_back(const Eigen::Vector3d& L, const Eigen::Vector3d& w, double dt) {
  const double a = w.squaredNorm() * dt * dt;
  double sinc, versin;  // sin(theta) / theta and (1 - cos theta) / theta^2
  if (a <= kSeriesMaxTheta * kSeriesMaxTheta) {
    // Horner in a with the coefficients (-1)^k / (2k+1)! and (-1)^k / (2k+2)!
    sinc = 1 + a * (-1.0 / 6 + a * (1.0 / 120 + a * (-1.0 / 5040 + a * (1.0 / 362880 +
                                                                      a * (-1.0 / 39916800)))));
    versin = 0.5 + a * (-1.0 / 24 + a * (1.0 / 720 + a * (-1.0 / 40320 + a * (1.0 / 3628800 +
                                                                           a * (-1.0 / 479001600)))));
  } else {
    const double theta = std::sqrt(a);
    if (!std::isfinite(theta)) return L;  // a NaN or infinite rate: left for the status check
    sinc = std::sin(theta) / theta;
    versin = (1 - std::cos(theta)) / a;
  }
  return L * (1 - a * versin) - w.cross(L) * (dt * sinc) + w * (w.dot(L) * dt * dt * versin);
}

void conserving_gyroscopic_step(btRigidBody& body, double dt) {
  const btMatrix3x3& R = body.getCenterOfMassTransform().getBasis();
  const btVector3 inv_j = body.getInvInertiaDiagLocal();
  const btVector3 wb_f = R.transpose() * body.getAngularVelocity();
  const Eigen::Vector3d inv_J(inv_j.x(), inv_j.y(), inv_j.z());
  const Eigen::Vector3d w0(wb_f.x(), wb_f.y(), wb_f.z());
  if (w0.squaredNorm() == 0) return;  // nothing turns
  const Eigen::Vector3d L = w0.cwiseQuotient(inv_J);
  Eigen::Vector3d w = w0;
  // contraction factor ~ dt |w| (0.02 at 20 rad/s): the third iterate is within ~1e-7 of
  // the fixed point relative to the step's rate change
  for (int it = 0; it < 3; ++it) w = inv_J.cwiseProduct(rotate_back(L, w, dt));
  const Eigen::Vector3d dw = w - w0;
  const btVector3 dw_w = R * btVector3(static_cast<btScalar>(dw.x()),
                                       static_cast<btScalar>(dw.y()),
                                       static_cast<btScalar>(dw.z()));
  body.setAngularVelocity(body.getAngularVelocity() + dw_w);
}

class QuadDynamicsWorld : public btDiscreteDynamicsWorld {
 public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
  bool conserving_gyro = true;

  void fixed_step(btScalar dt) {
    applyGravity();
    if (conserving_gyro)
      for (int i = 0; i < m_nonStaticRigidBodies.size(); ++i)
        conserving_gyroscopic_step(*m_nonStaticRigidBodies[i], dt);
    const int n = m_collisionObjects.size();
    if (n > 0) {
      btContactSolverInfo& info = getSolverInfo();
      info.m_timeStep = dt;
      m_constraintSolver->prepareSolve(n, 0);
      m_constraintSolver->solveGroup(&m_collisionObjects[0], n, nullptr, 0, nullptr, 0, info,
                                     nullptr, m_dispatcher1);
      m_constraintSolver->allSolved(info, nullptr);
    }
    integrateTransforms(dt);
    clearForces();
  }
};

}  // namespace

struct BulletWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  // bodies never pair up and the pair search is never run: the simple broadphase only
  // hands out proxies (the dbvt one would query every co-located body on insertion)
  btSimpleBroadphase broadphase{1 << 16};
  btSequentialImpulseConstraintSolver solver;
  QuadDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btSphereShape shape{0.1f};  // never collides (mask 0); Bullet needs a shape per body
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<char> enabled;
  std::vector<float> scale;  // unit_scale() of each body
  btScalar gravity;
  int body_flags;

  Impl(double g, Gyroscopic gyro)
      : gravity(static_cast<btScalar>(g)),
        body_flags(gyro == Gyroscopic::bullet_implicit_body ? BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY
                                                            : 0) {
    world.conserving_gyro = gyro == Gyroscopic::momentum_conserving;
    world.setGravity(btVector3(0, 0, -gravity));
    btContactSolverInfo& info = world.getSolverInfo();
    info.m_splitImpulse = false;  // no contacts: nothing to split
    info.m_numIterations = 1;
    world.setForceUpdateAllAabbs(false);
  }
  ~Impl() {
    for (size_t b = 0; b < bodies.size(); ++b)
      if (enabled[b]) world.removeRigidBody(bodies[b].get());
  }
  btRigidBody& body(int b) const {
    if (b < 0 || b >= static_cast<int>(bodies.size()))
      throw std::out_of_range("BulletWorld: body " + std::to_string(b) + " of " +
                              std::to_string(bodies.size()));
    return *bodies[b];
  }
};

BulletWorld::BulletWorld(double gravity_m_s2, Gyroscopic gyro)
    : impl_(std::make_unique<Impl>(gravity_m_s2, gyro)) {}
BulletWorld::~BulletWorld() = default;

int BulletWorld::add_body(double mass_kg, const Eigen::Vector3d& inertia_kgm2) {
  const double s = unit_scale(inertia_kgm2);
  btRigidBody::btRigidBodyConstructionInfo ci(
      static_cast<btScalar>(mass_kg * s), nullptr, &impl_->shape,
      btVector3(static_cast<btScalar>(inertia_kgm2.x() * s),
                static_cast<btScalar>(inertia_kgm2.y() * s),
                static_cast<btScalar>(inertia_kgm2.z() * s)));
  ci.m_linearDamping = 0;  // drag is applied explicitly as -K_drag v
  ci.m_angularDamping = 0;
  auto body = std::make_unique<btRigidBody>(ci);
  body->setActivationState(DISABLE_DEACTIVATION);
  body->setFlags(impl_->body_flags);
  impl_->world.addRigidBody(body.get(), 0, 0);
  body->setGravity(btVector3(0, 0, -impl_->gravity));
  impl_->bodies.push_back(std::move(body));
  impl_->enabled.push_back(1);
  impl_->scale.push_back(static_cast<float>(s));
  return static_cast<int>(impl_->bodies.size()) - 1;
}

int BulletWorld::size() const { return static_cast<int>(impl_->bodies.size()); }

void BulletWorld::set_mass(int b, double mass_kg, const Eigen::Vector3d& inertia_kgm2) {
  btRigidBody& body = impl_->body(b);
  const double s = unit_scale(inertia_kgm2);
  impl_->scale[b] = static_cast<float>(s);
  body.setMassProps(static_cast<btScalar>(mass_kg * s),
                    btVector3(static_cast<btScalar>(inertia_kgm2.x() * s),
                              static_cast<btScalar>(inertia_kgm2.y() * s),
                              static_cast<btScalar>(inertia_kgm2.z() * s)));
  body.setGravity(btVector3(0, 0, -impl_->gravity));  // gravity force scales with the mass
  body.updateInertiaTensor();
}

void BulletWorld::set_state(int b, const Eigen::Vector3d& p_w, const Eigen::Vector3d& v_w,
                            const Eigen::Quaterniond& q_wb, const Eigen::Vector3d& omega_b) {
  btRigidBody& body = impl_->body(b);
  const Eigen::Quaterniond q = q_wb.normalized();
  btTransform tf(btQuaternion(static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()),
                              static_cast<btScalar>(q.z()), static_cast<btScalar>(q.w())),
                 btVector3(static_cast<btScalar>(p_w.x()), static_cast<btScalar>(p_w.y()),
                           static_cast<btScalar>(p_w.z())));
  body.setCenterOfMassTransform(tf);  // also updates the world inertia tensor
  body.setInterpolationWorldTransform(tf);
  body.setLinearVelocity(btVector3(static_cast<btScalar>(v_w.x()),
                                   static_cast<btScalar>(v_w.y()),
                                   static_cast<btScalar>(v_w.z())));
  const Eigen::Vector3d omega_w = q * omega_b;
  body.setAngularVelocity(btVector3(static_cast<btScalar>(omega_w.x()),
                                    static_cast<btScalar>(omega_w.y()),
                                    static_cast<btScalar>(omega_w.z())));
  body.clearForces();
}

void BulletWorld::get_state(int b, Eigen::Vector3d& p_w, Eigen::Vector3d& v_w,
                            Eigen::Quaterniond& q_wb, Eigen::Vector3d& omega_b) const {
  const btRigidBody& body = impl_->body(b);
  const btTransform& tf = body.getCenterOfMassTransform();
  const btVector3& p = tf.getOrigin();
  const btQuaternion q = tf.getRotation();
  const btVector3& v = body.getLinearVelocity();
  const btVector3& w = body.getAngularVelocity();
  p_w = {p.x(), p.y(), p.z()};
  v_w = {v.x(), v.y(), v.z()};
  q_wb = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
  // the body-frame rate comes from the basis Bullet integrates with (not the rebuilt quaternion)
  const btVector3 wb = tf.getBasis().transpose() * w;
  omega_b = {wb.x(), wb.y(), wb.z()};
}

void BulletWorld::set_enabled(int b, bool on) {
  btRigidBody& body = impl_->body(b);
  if (static_cast<bool>(impl_->enabled[b]) == on) return;
  if (on) {
    impl_->world.addRigidBody(&body, 0, 0);
    body.setGravity(btVector3(0, 0, -impl_->gravity));
    body.setActivationState(DISABLE_DEACTIVATION);
  } else {
    impl_->world.removeRigidBody(&body);
  }
  impl_->enabled[b] = on ? 1 : 0;
}

bool BulletWorld::enabled(int b) const {
  impl_->body(b);
  return impl_->enabled[b] != 0;
}

bool BulletWorld::awake(int b) const {
  const btRigidBody& body = impl_->body(b);
  return body.isActive() && body.getActivationState() == DISABLE_DEACTIVATION;
}

void BulletWorld::read(int b, BodyFrame& out) const {
  const btRigidBody& body = *impl_->bodies[b];
  const btMatrix3x3& m = body.getCenterOfMassTransform().getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.R_wb[3 * r + c] = m[r][c];
  const btVector3& v = body.getLinearVelocity();
  const btVector3& w = body.getAngularVelocity();
  for (int k = 0; k < 3; ++k) {
    out.v_w[k] = v[k];
    out.omega_w[k] = w[k];
  }
}

void BulletWorld::apply(int b, const float force_w[3], const float torque_w[3]) {
  btRigidBody& body = *impl_->bodies[b];
  const float s = impl_->scale[b];
  body.applyCentralForce(btVector3(force_w[0] * s, force_w[1] * s, force_w[2] * s));
  body.applyTorque(btVector3(torque_w[0] * s, torque_w[1] * s, torque_w[2] * s));
}

void BulletWorld::step(double dt_s) { impl_->world.fixed_step(static_cast<btScalar>(dt_s)); }

}  // namespace gear::physics
