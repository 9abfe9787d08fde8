#include "wbe/sim/plant.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "bullet_util.hpp"
#include "wbe/sim/meshes.hpp"

// A missing BT_USE_DOUBLE_PRECISION against the -float64 libraries is an ABI break.
static_assert(sizeof(btScalar) == 8,
              "wbe_sim needs Bullet's double-precision build (bullet-float64)");

namespace wbe::sim {

using core::BodyJointKind;
using core::JointType;
using core::Status;

namespace {

constexpr int kRobotGroup = 1 << 6;
constexpr int kMaxPendingWrenches = 32;

/// A static object whose contact with the robot is a spring k and damper c as a whole.
struct Compliance {
  const btCollisionObject* object = nullptr;
  double stiffness = 0.0;  ///< [N/m]
  double damping = 0.0;    ///< [N s/m]
};

/// The multibody world, with the compliant contacts calibrated right before each solve.
///
/// Bullet turns a contact point's stiffness k_p and damping c_p into cfm = 1 / (dt (dt k_p +
/// c_p)) and erp = dt k_p / (dt k_p + c_p); at rest its sequential-impulse fixed point is
/// lambda cfm = erp depth / dt, i.e. a force k_p depth *per point*. A flat face resting on a
/// plane has up to 4 manifold points per link, so an object's k given per point made the
/// contact n times stiffer (the standing robot sank 0.73 mm where W/k = 3.2 mm). Here each of
/// the n points touching a compliant object gets k/n and c/n, so the object as a whole is the
/// spring k: n points at a common depth d carry k d in total.
class CompliantWorld : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;
  std::array<Compliance, 2> compliant{};
  int n_compliant = 0;

  void solveConstraints(btContactSolverInfo& info) override {
    btDispatcher* dispatcher = getDispatcher();
    const int nm = dispatcher->getNumManifolds();
    for (int c = 0; c < n_compliant; ++c) {
      const Compliance& object = compliant[c];
      int points = 0;
      for (int m = 0; m < nm; ++m) {
        const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
        if (manifold->getBody0() != object.object && manifold->getBody1() != object.object) {
          continue;
        }
        for (int k = 0; k < manifold->getNumContacts(); ++k) {
          if (manifold->getContactPoint(k).getDistance() <= 0.0) {
            ++points;
          }
        }
      }
      const double n = std::max(points, 1);
      for (int m = 0; m < nm; ++m) {
        btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
        if (manifold->getBody0() != object.object && manifold->getBody1() != object.object) {
          continue;
        }
        for (int k = 0; k < manifold->getNumContacts(); ++k) {
          btManifoldPoint& pt = manifold->getContactPoint(k);
          pt.m_contactPointFlags |= BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING;
          pt.m_contactPointFlags &=
              ~(BT_CONTACT_FLAG_HAS_CONTACT_CFM | BT_CONTACT_FLAG_HAS_CONTACT_ERP);
          pt.m_combinedContactStiffness1 = object.stiffness / n;
          pt.m_combinedContactDamping1 = object.damping / n;
        }
      }
    }
    btMultiBodyDynamicsWorld::solveConstraints(info);
  }
};

/// A mesh's reduced hull, scaled; read once per process per (file, scale, directions).
struct CachedHull {
  std::vector<Vec3> points;
};

std::shared_ptr<const CachedHull> LoadHull(const std::filesystem::path& file, const Vec3& scale,
                                           int directions) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const CachedHull>> cache;
  std::error_code ec;
  const auto canonical = std::filesystem::weakly_canonical(file, ec);
  std::ostringstream key;
  key.precision(17);
  key << (ec ? file : canonical).string() << '|' << scale.x() << ' ' << scale.y() << ' '
      << scale.z() << '|' << directions;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(key.str()); it != cache.end()) {
      return it->second;
    }
  }
  StlMesh mesh = ReadBinaryStl(file);  // throws MeshError naming the file
  for (Vec3& v : mesh.vertices) {
    v = v.cwiseProduct(scale);
  }
  auto hull = std::make_shared<CachedHull>();
  hull->points = ReducedHullPoints(mesh.vertices, directions);
  const std::lock_guard<std::mutex> lock(mutex);
  cache.emplace(key.str(), hull);
  return hull;
}

/// Edge lengths of the uniform box with a link's mass and principal moments, and its axes.
bool InertiaBox(double mass, const Mat3& inertia, Vec3* size, Mat3* axes) {
  if (!(mass > 0.0) || !inertia.allFinite()) {
    return false;
  }
  Eigen::SelfAdjointEigenSolver<Mat3> eig(0.5 * (inertia + inertia.transpose()));
  Mat3 Q = eig.eigenvectors();
  if (Q.determinant() < 0.0) {
    Q.col(2) = -Q.col(2);
  }
  const Vec3 I = eig.eigenvalues();
  // I1 = m (b^2 + c^2) / 12, ...  =>  a^2 = 6 (I2 + I3 - I1) / m
  for (int i = 0; i < 3; ++i) {
    const double sq = 6.0 * (I.sum() - 2.0 * I[i]) / mass;
    (*size)[i] = std::sqrt(std::max(sq, 1e-6));  // at least 1 mm
  }
  *axes = Q;
  return true;
}

}  // namespace

struct Plant::Bullet {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  CompliantWorld world{&dispatcher, &broadphase, &solver, &config};
  std::unique_ptr<btMultiBody> mb;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;  ///< index = body
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  std::unique_ptr<btCollisionObject> ground;
  std::unique_ptr<btCollisionObject> wall;
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  btAlignedObjectArray<btVector3> omega, vel;

  ~Bullet() {
    for (auto& limit : limits) {
      world.removeMultiBodyConstraint(limit.get());
    }
    for (auto& collider : colliders) {
      if (collider) {
        world.removeCollisionObject(collider.get());
      }
    }
    if (ground) {
      world.removeCollisionObject(ground.get());
    }
    if (wall) {
      world.removeCollisionObject(wall.get());
    }
    if (mb) {
      world.removeMultiBody(mb.get());
    }
  }
};

Plant::Plant(const core::Model& model, const PlantOptions& options)
    : model_(model), options_(options), bt_(std::make_unique<Bullet>()) {
  nb_ = model.nbodies();
  nq_ = model.nq();
  const std::string who = "sim: model '" + model.robot_name() + "': ";
  if (!(options.time_step > 0.0) || !std::isfinite(options.time_step)) {
    throw std::runtime_error(who + "time step must be positive, got " +
                             std::to_string(options.time_step));
  }
  const auto& bodies = model.bodies();
  X_body_link_.resize(nb_);
  mass_.resize(nb_);
  inertia_diag_.resize(nb_);
  axis_link_.assign(nb_, Vec3::UnitZ());
  body_frame_.resize(nb_);
  for (BodyIndex b = 0; b < nb_; ++b) {
    const core::Body& body = bodies[b];
    const auto frame = model.FindFrame(body.name);
    if (!frame) {
      throw std::runtime_error(who + "body '" + body.name + "' has no frame of its name");
    }
    body_frame_[b] = *frame;
    const double m = body.inertia.mass;
    if (!(m > 0.0)) {
      throw std::runtime_error(who + "body '" + body.name +
                               "' has no mass; a Bullet link needs one (links: " +
                               std::to_string(body.links.size()) + ")");
    }
    const Vec3 com = body.inertia.com();
    const Mat3 I_com = body.inertia.InertiaAboutCom();
    Eigen::SelfAdjointEigenSolver<Mat3> eig(0.5 * (I_com + I_com.transpose()));
    Mat3 Q = eig.eigenvectors();
    if (Q.determinant() < 0.0) {
      Q.col(2) = -Q.col(2);
    }
    Vec3 d = eig.eigenvalues();
    const double floor = 1e-9 * std::max(d.sum(), 1e-12);
    d = d.cwiseMax(floor);
    X_body_link_[b] = Transform{Q, com};
    mass_[b] = m;
    inertia_diag_[b] = d;
    axis_link_[b] = Q.transpose() * Vec3::UnitZ();
  }

  // --- the multibody ---
  auto& bt = *bt_;
  bt.mb = std::make_unique<btMultiBody>(nb_ - 1, mass_[0], ToBt(inertia_diag_[0]),
                                        options.fixed_base, /*canSleep=*/false);
  btMultiBody& mb = *bt.mb;
  for (BodyIndex b = 1; b < nb_; ++b) {
    const core::Body& body = bodies[b];
    const int i = b - 1;
    const int parent_link = body.parent - 1;
    const Transform& Lp = X_body_link_[body.parent];
    const Transform& Lc = X_body_link_[b];
    const Transform& J = body.X_parent_joint;
    // R_Lp_Lc at q = 0; Bullet wants the rotation of parent-frame vectors into this frame.
    const Mat3 R_Lp_Lc = Lp.R.transpose() * J.R * Lc.R;
    const btQuaternion rot_parent_to_this = ToBtQuat(R_Lp_Lc.transpose());
    const Vec3 parent_com_to_pivot = Lp.R.transpose() * (J.p - Lp.p);
    const Vec3 pivot_to_com = Lc.R.transpose() * Lc.p;
    if (body.kind == BodyJointKind::kMoving) {
      const core::Joint& joint = model.joints()[body.joint];
      if (joint.type == JointType::kPrismatic) {
        mb.setupPrismatic(i, mass_[b], ToBt(inertia_diag_[b]), parent_link, rot_parent_to_this,
                          ToBt(axis_link_[b]), ToBt(parent_com_to_pivot), ToBt(pivot_to_com), true);
      } else {
        mb.setupRevolute(i, mass_[b], ToBt(inertia_diag_[b]), parent_link, rot_parent_to_this,
                         ToBt(axis_link_[b]), ToBt(parent_com_to_pivot), ToBt(pivot_to_com), true);
      }
    } else {
      mb.setupFixed(i, mass_[b], ToBt(inertia_diag_[b]), parent_link, rot_parent_to_this,
                    ToBt(parent_com_to_pivot), ToBt(pivot_to_com));
    }
  }
  mb.finalizeMultiDof();
  // Bullet's defaults are wrong for a plant: link damping 0.04, sleeping on; the coordinate
  // velocity cap is set explicitly to 100 rad/s.
  mb.setLinearDamping(0.0);
  mb.setAngularDamping(0.0);
  mb.setMaxCoordinateVelocity(100.0);
  mb.setCanSleep(false);
  mb.setHasSelfCollision(false);
  mb.setUseGyroTerm(true);
  bt.world.addMultiBody(&mb, kRobotGroup, btBroadphaseProxy::StaticFilter);
  bt.world.setGravity(ToBt(options.gravity_world));
  bt.world.getSolverInfo().m_numIterations = options.solver_iterations;

  dof_of_joint_.assign(nq_, 0);
  for (BodyIndex b = 1; b < nb_; ++b) {
    if (bodies[b].kind == BodyJointKind::kMoving) {
      dof_of_joint_[bodies[b].joint] = mb.getLink(b - 1).m_dofOffset;
    }
  }

  // --- colliders: every link gets one (an empty compound at least) ---
  std::vector<btCompoundShape*> compounds(nb_);
  for (BodyIndex b = 0; b < nb_; ++b) {
    auto shape = std::make_unique<btCompoundShape>();
    compounds[b] = shape.get();
    bt.shapes.push_back(std::move(shape));
  }
  for (const BoxCollider& box : options.boxes) {
    const auto frame = model.FindFrame(box.frame);
    if (!frame) {
      throw std::runtime_error(who + "collision box on unknown frame '" + box.frame + "'");
    }
    if (!(box.size.minCoeff() > 0.0)) {
      throw std::runtime_error(who + "collision box on frame '" + box.frame +
                               "' needs positive sizes");
    }
    const core::Frame& f = model.frames()[*frame];
    const Transform X_link_box = X_body_link_[f.body].Inverse() * f.X_body_frame * box.X_frame_box;
    auto shape = std::make_unique<btBoxShape>(ToBt(Vec3(0.5 * box.size)));
    compounds[f.body]->addChildShape(ToBt(X_link_box), shape.get());
    bt.shapes.push_back(std::move(shape));
    LinkCollider info;
    info.link = box.frame;
    info.body = f.body;
    info.kind = LinkCollider::Kind::kBox;
    info.X_body_shape = f.X_body_frame * box.X_frame_box;
    info.box_size = box.size;
    colliders_.push_back(std::move(info));
  }
  if (options.urdf_colliders) {
    BuildUrdfColliders(compounds);
  }
  bt.colliders.resize(nb_);
  for (BodyIndex b = 0; b < nb_; ++b) {
    auto collider = std::make_unique<btMultiBodyLinkCollider>(&mb, b - 1);
    collider->setCollisionShape(compounds[b]);
    collider->setFriction(1.0);
    collider->setRestitution(0.0);
    collider->setUserIndex(b);
    bt.world.addCollisionObject(collider.get(), kRobotGroup, btBroadphaseProxy::StaticFilter);
    if (b == 0) {
      mb.setBaseCollider(collider.get());
    } else {
      mb.getLink(b - 1).m_collider = collider.get();
    }
    bt.colliders[b] = std::move(collider);
  }
  if (options.ground) {
    auto plane = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), options.ground_height);
    bt.ground = std::make_unique<btCollisionObject>();
    bt.ground->setCollisionShape(plane.get());
    bt.ground->setFriction(options.ground_friction);
    bt.ground->setRestitution(0.0);
    bt.shapes.push_back(std::move(plane));
    bt.world.addCollisionObject(bt.ground.get(), btBroadphaseProxy::StaticFilter,
                                btBroadphaseProxy::AllFilter);
    if (options.ground_stiffness > 0.0) {
      bt.world.compliant[bt.world.n_compliant++] = {bt.ground.get(), options.ground_stiffness,
                                                    options.ground_damping};
    } else if (options.ground_stiffness < 0.0 || options.ground_damping < 0.0) {
      throw std::runtime_error(who + "ground stiffness and damping must not be negative");
    }
  }
  if (options.wall) {
    const CompliantWall& w = *options.wall;
    auto box = std::make_unique<btBoxShape>(ToBt(Vec3(0.5 * w.size)));
    bt.wall = std::make_unique<btCollisionObject>();
    bt.wall->setCollisionShape(box.get());
    bt.wall->setWorldTransform(ToBt(w.X_world_wall));
    bt.wall->setFriction(w.friction);
    if (!(w.stiffness > 0.0) || !(w.damping >= 0.0)) {
      throw std::runtime_error(who + "the wall needs a positive stiffness and a damping >= 0");
    }
    bt.world.compliant[bt.world.n_compliant++] = {bt.wall.get(), w.stiffness, w.damping};
    bt.shapes.push_back(std::move(box));
    bt.world.addCollisionObject(bt.wall.get(), btBroadphaseProxy::StaticFilter,
                                btBroadphaseProxy::AllFilter);
  }

  if (options.joint_limits) {
    for (BodyIndex b = 1; b < nb_; ++b) {
      if (bodies[b].kind != BodyJointKind::kMoving) {
        continue;
      }
      const core::Joint& joint = model.joints()[bodies[b].joint];
      if (!joint.has_position_limits || !(joint.lower < joint.upper)) {
        continue;
      }
      auto limit =
          std::make_unique<btMultiBodyJointLimitConstraint>(&mb, b - 1, joint.lower, joint.upper);
      bt.world.addMultiBodyConstraint(limit.get());
      bt.limits.push_back(std::move(limit));
    }
  }

  // --- buffers ---
  bt.world_to_local.resize(nb_, btQuaternion::getIdentity());
  bt.local_origin.resize(nb_, btVector3(0, 0, 0));
  bt.omega.resize(nb_, btVector3(0, 0, 0));
  bt.vel.resize(nb_, btVector3(0, 0, 0));
  for (auto* v : {&R_}) {
    v->assign(nb_, Mat3::Identity());
  }
  for (auto* v : {&c_, &w_, &v_, &alpha_, &a_, &f_ext_, &n_ext_, &f_contact_, &n_contact_,
                  &f_applied_, &n_applied_, &F_sub_, &N_sub_, &Fe_sub_, &Ne_sub_}) {
    v->assign(nb_, Vec3::Zero());
  }
  u_start_ = VecX::Zero(6 + nq_);
  u_end_ = VecX::Zero(6 + nq_);
  tau_cmd_ = VecX::Zero(nq_);
  q_start_ = VecX::Zero(nq_);
  pending_.reserve(kMaxPendingWrenches);
  truth_.q = VecX::Zero(nq_);
  truth_.dq = VecX::Zero(nq_);
  truth_.ddq = VecX::Zero(nq_);
  truth_.tau = VecX::Zero(nq_);
  truth_.tau_external = VecX::Zero(nq_);
  truth_.ft.assign(model.sensors().size(), Vec6::Zero());
  truth_.contact_wrench.assign(nb_, Vec6::Zero());
  truth_.applied_wrench.assign(nb_, Vec6::Zero());
  truth_.in_contact.assign(nb_, false);

  SetState(VecX::Zero(nq_), VecX::Zero(nq_), options.X_world_base);
}

Plant::~Plant() = default;

double Plant::LowestColliderHeight() const {
  double lowest = std::numeric_limits<double>::infinity();
  for (const LinkCollider& c : colliders_) {
    const Transform X = FramePoseWorld(body_frame_[c.body]) * c.X_body_shape;
    auto consider = [&](const Vec3& p) { lowest = std::min(lowest, X.Apply(p).z()); };
    switch (c.kind) {
      case LinkCollider::Kind::kMeshHull:
        for (const Vec3& p : c.hull_points) {
          consider(p);
        }
        break;
      case LinkCollider::Kind::kSphere:
        lowest = std::min(lowest, X.p.z() - c.radius);
        break;
      default: {
        // boxes exactly; a cylinder by its bounding box (conservative)
        const Vec3 half = c.kind == LinkCollider::Kind::kCylinder
                              ? Vec3(c.radius, c.radius, 0.5 * c.length)
                              : Vec3(0.5 * c.box_size);
        for (int k = 0; k < 8; ++k) {
          consider(Vec3((k & 1) != 0 ? half.x() : -half.x(), (k & 2) != 0 ? half.y() : -half.y(),
                        (k & 4) != 0 ? half.z() : -half.z()));
        }
      }
    }
  }
  return lowest;
}

void Plant::BuildUrdfColliders(const std::vector<btCompoundShape*>& compounds) {
  const std::filesystem::path urdf = model_.source();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(urdf, ec)) {
    warnings_.push_back("model '" + model_.robot_name() + "': its source '" + model_.source() +
                        "' is not a file, so no colliders come from its <collision> elements");
    return;
  }
  const std::vector<UrdfCollision> collisions = ReadUrdfCollisions(urdf);
  auto& bt = *bt_;
  for (const UrdfCollision& c : collisions) {
    const auto frame = model_.FindFrame(c.link);
    if (!frame) {
      warnings_.push_back(urdf.string() + ": link '" + c.link +
                          "' has a <collision> but is not a frame of the model; skipped");
      continue;
    }
    const core::Frame& f = model_.frames()[*frame];
    LinkCollider info;
    info.link = c.link;
    info.body = f.body;
    info.X_body_shape = f.X_body_frame * c.X_link_geometry;
    std::unique_ptr<btCollisionShape> shape;
    switch (c.kind) {
      case UrdfCollision::Kind::kMesh: {
        std::string failure;
        try {
          info.mesh = ResolveMeshUri(c.uri, urdf, options_.package_roots);
          const auto hull = LoadHull(info.mesh, c.scale, options_.hull_directions);
          info.kind = LinkCollider::Kind::kMeshHull;
          info.hull_points = hull->points;
          auto convex = std::make_unique<btConvexHullShape>();
          for (const Vec3& p : hull->points) {
            convex->addPoint(ToBt(p), false);
          }
          convex->recalcLocalAabb();
          // The hull is the mesh's outline: no margin around it (Bullet's default is 4 cm).
          convex->setMargin(0.0);
          shape = std::move(convex);
        } catch (const MeshError& e) {
          failure = e.what();
        }
        if (!shape) {
          Vec3 size;
          Mat3 axes;
          if (!InertiaBox(c.mass, c.inertia, &size, &axes)) {
            warnings_.push_back("link '" + c.link + "': collision mesh '" + c.uri + "' unusable (" +
                                failure +
                                "), and the link has no mass to fit a box to: no collider");
            continue;
          }
          info.kind = LinkCollider::Kind::kFallbackBox;
          info.X_body_shape = f.X_body_frame * c.X_link_inertial * Transform{axes, Vec3::Zero()};
          info.box_size = size;
          shape = std::make_unique<btBoxShape>(ToBt(Vec3(0.5 * size)));
          std::ostringstream dims;
          dims << size.x() << " x " << size.y() << " x " << size.z() << " m";
          warnings_.push_back("link '" + c.link + "': collision mesh '" + c.uri + "' unusable (" +
                              failure + "); using a box with the link's inertia (" + dims.str() +
                              ")");
        }
        break;
      }
      case UrdfCollision::Kind::kBox:
        if (!(c.size.minCoeff() > 0.0)) {
          warnings_.push_back(urdf.string() + ": link '" + c.link +
                              "': <box> needs positive sizes; skipped");
          continue;
        }
        info.kind = LinkCollider::Kind::kBox;
        info.box_size = c.size;
        shape = std::make_unique<btBoxShape>(ToBt(Vec3(0.5 * c.size)));
        break;
      case UrdfCollision::Kind::kSphere:
        if (!(c.radius > 0.0)) {
          warnings_.push_back(urdf.string() + ": link '" + c.link +
                              "': <sphere> needs a positive radius; skipped");
          continue;
        }
        info.kind = LinkCollider::Kind::kSphere;
        info.radius = c.radius;
        shape = std::make_unique<btSphereShape>(c.radius);
        break;
      case UrdfCollision::Kind::kCylinder:
        if (!(c.radius > 0.0) || !(c.length > 0.0)) {
          warnings_.push_back(urdf.string() + ": link '" + c.link +
                              "': <cylinder> needs a positive radius and length; skipped");
          continue;
        }
        info.kind = LinkCollider::Kind::kCylinder;
        info.radius = c.radius;
        info.length = c.length;
        shape = std::make_unique<btCylinderShapeZ>(btVector3(c.radius, c.radius, 0.5 * c.length));
        break;
    }
    const Transform X_link_shape = X_body_link_[info.body].Inverse() * info.X_body_shape;
    compounds[info.body]->addChildShape(ToBt(X_link_shape), shape.get());
    bt.shapes.push_back(std::move(shape));
    colliders_.push_back(std::move(info));
  }
}

void Plant::SetState(const VecX& q, const VecX& dq, const Transform& X_world_base,
                     const Vec3& v_base_world, const Vec3& w_base_world) {
  if (q.size() != nq_ || dq.size() != nq_) {
    throw std::invalid_argument("sim: SetState: expected " + std::to_string(nq_) +
                                " joint positions and velocities, got " + std::to_string(q.size()) +
                                " and " + std::to_string(dq.size()));
  }
  btMultiBody& mb = *bt_->mb;
  const Transform X_world_link0 = X_world_base * X_body_link_[0];
  mb.setBaseWorldTransform(ToBt(X_world_link0));
  const Vec3 r = X_world_link0.p - X_world_base.p;
  mb.setBaseVel(ToBt(Vec3(v_base_world + w_base_world.cross(r))));
  mb.setBaseOmega(ToBt(w_base_world));
  if (options_.fixed_base) {
    mb.setBaseVel(btVector3(0, 0, 0));
    mb.setBaseOmega(btVector3(0, 0, 0));
  }
  const auto& bodies = model_.bodies();
  for (BodyIndex b = 1; b < nb_; ++b) {
    if (bodies[b].kind == BodyJointKind::kMoving) {
      mb.setJointPos(b - 1, q[bodies[b].joint]);
      mb.setJointVel(b - 1, dq[bodies[b].joint]);
    }
  }
  mb.forwardKinematics(bt_->world_to_local, bt_->local_origin);
  mb.updateCollisionObjectWorldTransforms(bt_->world_to_local, bt_->local_origin);
  CaptureStartKinematics();
  for (BodyIndex b = 0; b < nb_; ++b) {
    alpha_[b].setZero();
    a_[b].setZero();
  }
  truth_.q = q;
  truth_.dq = dq;
  truth_.ddq.setZero();
  truth_.t = time_;
  truth_.X_world_base = FramePoseWorld(0);
}

Status Plant::SetJointTorques(const Eigen::Ref<const VecX>& tau) {
  if (tau.size() != nq_) {
    return Status::kBadSize;
  }
  if (!tau.allFinite()) {
    return Status::kNonFinite;
  }
  tau_cmd_ = tau;
  return Status::kOk;
}

Status Plant::AddExternalWrench(const FrameWrench& wrench) {
  if (wrench.frame < 0 || wrench.frame >= static_cast<int>(model_.frames().size())) {
    return Status::kBadIndex;
  }
  if (!wrench.point.allFinite() || !wrench.force.allFinite() || !wrench.moment.allFinite()) {
    return Status::kNonFinite;
  }
  if (static_cast<int>(pending_.size()) >= kMaxPendingWrenches) {
    return Status::kBadSize;
  }
  pending_.push_back(wrench);
  return Status::kOk;
}

void Plant::CaptureStartKinematics() {
  btMultiBody& mb = *bt_->mb;
  mb.forwardKinematics(bt_->world_to_local, bt_->local_origin);
  mb.compTreeLinkVelocities(&bt_->omega[0], &bt_->vel[0]);
  for (BodyIndex b = 0; b < nb_; ++b) {
    R_[b] = ToEigen(btMatrix3x3(bt_->world_to_local[b])).transpose();
    c_[b] = ToEigen(bt_->local_origin[b]);
    w_[b] = R_[b] * ToEigen(bt_->omega[b]);
    v_[b] = R_[b] * ToEigen(bt_->vel[b]);
  }
  const btScalar* u = mb.getVelocityVector();
  for (int k = 0; k < 6 + nq_; ++k) {
    u_start_[k] = u[k];
  }
  const auto& bodies = model_.bodies();
  for (BodyIndex b = 1; b < nb_; ++b) {
    if (bodies[b].kind == BodyJointKind::kMoving) {
      q_start_[bodies[b].joint] = mb.getJointPos(b - 1);
    }
  }
}

void Plant::ForwardAccelerations() {
  const auto& bodies = model_.bodies();
  const double dt = options_.time_step;
  if (options_.fixed_base) {
    alpha_[0].setZero();
    a_[0].setZero();
  } else {
    alpha_[0] = (u_end_.segment<3>(0) - u_start_.segment<3>(0)) / dt;
    a_[0] = (u_end_.segment<3>(3) - u_start_.segment<3>(3)) / dt;
  }
  for (BodyIndex b = 1; b < nb_; ++b) {
    const core::Body& body = bodies[b];
    const BodyIndex p = body.parent;
    const Vec3& wp = w_[p];
    const Vec3& ap = alpha_[p];
    if (body.kind != BodyJointKind::kMoving) {
      const Vec3 r = c_[b] - c_[p];
      alpha_[b] = ap;
      a_[b] = a_[p] + ap.cross(r) + wp.cross(wp.cross(r));
      continue;
    }
    const int k = 6 + dof_of_joint_[body.joint];
    const double qd = u_start_[k];
    const double qdd = (u_end_[k] - u_start_[k]) / dt;
    const Vec3 axis = R_[b] * axis_link_[b];
    if (model_.joints()[body.joint].type == JointType::kPrismatic) {
      const Vec3 r = c_[b] - c_[p];
      alpha_[b] = ap;
      a_[b] = a_[p] + ap.cross(r) + wp.cross(wp.cross(r)) + 2.0 * wp.cross(qd * axis) + qdd * axis;
      continue;
    }
    // The pivot (body origin) is fixed in both the parent and the child.
    const Vec3 pivot = c_[b] - R_[b] * (X_body_link_[b].R.transpose() * X_body_link_[b].p);
    const Vec3 d = pivot - c_[p];
    const Vec3 e = c_[b] - pivot;
    const Vec3& wb = w_[b];
    alpha_[b] = ap + qdd * axis + qd * wp.cross(axis);
    const Vec3 a_pivot = a_[p] + ap.cross(d) + wp.cross(wp.cross(d));
    a_[b] = a_pivot + alpha_[b].cross(e) + wb.cross(wb.cross(e));
  }
}

void Plant::GatherContacts() {
  const double dt = options_.time_step;
  btCollisionDispatcher& dispatcher = bt_->dispatcher;
  const btMultiBody* mb = bt_->mb.get();
  int points = 0;
  int penetrating = 0;
  double depth_sum = 0.0;
  double depth_max = 0.0;
  for (BodyIndex b = 0; b < nb_; ++b) {
    f_contact_[b].setZero();
    n_contact_[b].setZero();
    truth_.in_contact[b] = false;
  }
  const int nm = dispatcher.getNumManifolds();
  for (int m = 0; m < nm; ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    const auto* c0 = btMultiBodyLinkCollider::upcast(manifold->getBody0());
    const auto* c1 = btMultiBodyLinkCollider::upcast(manifold->getBody1());
    const bool robot0 = c0 != nullptr && c0->m_multiBody == mb;
    const bool robot1 = c1 != nullptr && c1->m_multiBody == mb;
    if (!robot0 && !robot1) {
      continue;
    }
    for (int k = 0; k < manifold->getNumContacts(); ++k) {
      const btManifoldPoint& pt = manifold->getContactPoint(k);
      if (pt.getDistance() <= 0.0) {
        depth_sum -= pt.getDistance();
        depth_max = std::max(depth_max, -pt.getDistance());
        ++penetrating;
      }
      const btVector3 impulse = pt.m_normalWorldOnB * pt.m_appliedImpulse +
                                pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
      const Vec3 force_on_0 = ToEigen(impulse) / dt;
      if (force_on_0.squaredNorm() == 0.0) {
        continue;
      }
      ++points;
      if (robot0) {
        const BodyIndex b = c0->m_link + 1;
        const Vec3 p = ToEigen(pt.getPositionWorldOnA());
        f_contact_[b] += force_on_0;
        n_contact_[b] += (p - c_[b]).cross(force_on_0);
        truth_.in_contact[b] = true;
      }
      if (robot1) {
        const BodyIndex b = c1->m_link + 1;
        const Vec3 p = ToEigen(pt.getPositionWorldOnB());
        f_contact_[b] -= force_on_0;
        n_contact_[b] -= (p - c_[b]).cross(force_on_0);
        truth_.in_contact[b] = true;
      }
    }
  }
  truth_.contact_points = points;
  truth_.penetration_mean = penetrating > 0 ? depth_sum / penetrating : 0.0;
  truth_.penetration_max = depth_max;
}

void Plant::NewtonEuler() {
  const auto& bodies = model_.bodies();
  const Vec3& g = options_.gravity_world;
  for (BodyIndex b = 0; b < nb_; ++b) {
    f_ext_[b] = f_contact_[b] + f_applied_[b];
    n_ext_[b] = n_contact_[b] + n_applied_[b];
    const Mat3 I = R_[b] * inertia_diag_[b].asDiagonal() * R_[b].transpose();
    const Vec3 f = mass_[b] * (a_[b] - g) - f_ext_[b];
    const Vec3 n = I * alpha_[b] + w_[b].cross(I * w_[b]) - n_ext_[b];
    F_sub_[b] = f;
    N_sub_[b] = n + c_[b].cross(f);
    Fe_sub_[b] = f_ext_[b];
    Ne_sub_[b] = n_ext_[b] + c_[b].cross(f_ext_[b]);
  }
  for (BodyIndex b = nb_ - 1; b >= 1; --b) {
    const BodyIndex p = bodies[b].parent;
    F_sub_[p] += F_sub_[b];
    N_sub_[p] += N_sub_[b];
    Fe_sub_[p] += Fe_sub_[b];
    Ne_sub_[p] += Ne_sub_[b];
  }
  for (BodyIndex b = 1; b < nb_; ++b) {
    const core::Body& body = bodies[b];
    if (body.kind != BodyJointKind::kMoving) {
      continue;
    }
    const Vec3 axis = R_[b] * axis_link_[b];
    const Vec3 pivot = c_[b] - R_[b] * (X_body_link_[b].R.transpose() * X_body_link_[b].p);
    double tau = 0.0;
    double tau_e = 0.0;
    if (model_.joints()[body.joint].type == JointType::kPrismatic) {
      tau = axis.dot(F_sub_[b]);
      tau_e = axis.dot(Fe_sub_[b]);
    } else {
      tau = axis.dot(N_sub_[b] - pivot.cross(F_sub_[b]));
      tau_e = axis.dot(Ne_sub_[b] - pivot.cross(Fe_sub_[b]));
    }
    truth_.tau[body.joint] = tau;
    truth_.tau_external[body.joint] = tau_e;
  }
  {
    const Transform X = FramePoseWorld(0);
    truth_.base_wrench.head<3>() = X.R.transpose() * F_sub_[0];
    truth_.base_wrench.tail<3>() = X.R.transpose() * (N_sub_[0] - X.p.cross(F_sub_[0]));
  }
  // F/T sensors: W = wrench the parent side exerts on the tree-child subtree (about O).
  const auto& sensors = model_.sensors();
  for (size_t s = 0; s < sensors.size(); ++s) {
    const core::FtSensor& sensor = sensors[s];
    const Vec3 F = F_sub_[sensor.body];
    const Vec3 N = N_sub_[sensor.body];
    // child_to_parent: the URDF child acts on the URDF parent. When the child is the tree
    // child, that is minus W; otherwise W itself.
    double sign = sensor.child_is_tree_child ? -1.0 : 1.0;
    if (sensor.direction == core::FtDirection::kParentToChild) {
      sign = -sign;
    }
    const Transform X = FramePoseWorld(sensor.frame);
    const Vec3 n_at_frame = N - X.p.cross(F);
    truth_.ft[s].head<3>() = sign * (X.R.transpose() * F);
    truth_.ft[s].tail<3>() = sign * (X.R.transpose() * n_at_frame);
  }
  // Contact and applied wrenches per body, at the body's root link frame.
  for (BodyIndex b = 0; b < nb_; ++b) {
    const Transform X = FramePoseWorld(body_frame_[b]);
    const Vec3 r = c_[b] - X.p;
    truth_.contact_wrench[b].head<3>() = X.R.transpose() * f_contact_[b];
    truth_.contact_wrench[b].tail<3>() = X.R.transpose() * (n_contact_[b] + r.cross(f_contact_[b]));
    truth_.applied_wrench[b].head<3>() = X.R.transpose() * f_applied_[b];
    truth_.applied_wrench[b].tail<3>() = X.R.transpose() * (n_applied_[b] + r.cross(f_applied_[b]));
  }
}

Status Plant::Step() {
  btMultiBody& mb = *bt_->mb;
  const double dt = options_.time_step;
  CaptureStartKinematics();
  const auto& bodies = model_.bodies();
  mb.clearForcesAndTorques();
  // Joint torques as equal and opposite link torques (addJointTorque spoils Bullet's
  // bookkeeping; see docs/sim.md).
  for (BodyIndex b = 1; b < nb_; ++b) {
    const core::Body& body = bodies[b];
    if (body.kind != BodyJointKind::kMoving) {
      continue;
    }
    const double tau = tau_cmd_[body.joint];
    const Vec3 axis = R_[b] * axis_link_[b];
    const BodyIndex p = body.parent;
    if (model_.joints()[body.joint].type == JointType::kPrismatic) {
      const Vec3 f = tau * axis;
      mb.addLinkForce(b - 1, ToBt(f));
      const Vec3 moment_on_parent = (c_[b] - c_[p]).cross(-f);
      if (p == 0) {
        mb.addBaseForce(ToBt(Vec3(-f)));
        mb.addBaseTorque(ToBt(moment_on_parent));
      } else {
        mb.addLinkForce(p - 1, ToBt(Vec3(-f)));
        mb.addLinkTorque(p - 1, ToBt(moment_on_parent));
      }
      continue;
    }
    const Vec3 t = tau * axis;
    mb.addLinkTorque(b - 1, ToBt(t));
    if (p == 0) {
      mb.addBaseTorque(ToBt(Vec3(-t)));
    } else {
      mb.addLinkTorque(p - 1, ToBt(Vec3(-t)));
    }
  }
  for (BodyIndex b = 0; b < nb_; ++b) {
    f_applied_[b].setZero();
    n_applied_[b].setZero();
  }
  for (const FrameWrench& w : pending_) {
    const core::Frame& frame = model_.frames()[w.frame];
    const BodyIndex b = frame.body;
    const Transform X = FramePoseWorld(w.frame);
    const Vec3 f = w.world_axes ? w.force : Vec3(X.R * w.force);
    const Vec3 m = w.world_axes ? w.moment : Vec3(X.R * w.moment);
    const Vec3 n = m + (X.Apply(w.point) - c_[b]).cross(f);  // about the COM
    f_applied_[b] += f;
    n_applied_[b] += n;
    if (b == 0) {
      mb.addBaseForce(ToBt(f));
      mb.addBaseTorque(ToBt(n));
    } else {
      mb.addLinkForce(b - 1, ToBt(f));
      mb.addLinkTorque(b - 1, ToBt(n));
    }
  }
  pending_.clear();

  // Variable-step mode (maxSubSteps = 0): exactly one internal step of exactly dt.
  bt_->world.stepSimulation(dt, 0, dt);

  const btScalar* u = mb.getVelocityVector();
  for (int k = 0; k < 6 + nq_; ++k) {
    u_end_[k] = u[k];
  }
  GatherContacts();
  ForwardAccelerations();
  NewtonEuler();

  for (BodyIndex b = 1; b < nb_; ++b) {
    if (bodies[b].kind != BodyJointKind::kMoving) {
      continue;
    }
    const JointIndex j = bodies[b].joint;
    const int k = 6 + dof_of_joint_[j];
    truth_.q[j] = q_start_[j];
    truth_.dq[j] = u_start_[k];
    truth_.ddq[j] = (u_end_[k] - u_start_[k]) / dt;
  }
  truth_.t = time_;
  truth_.X_world_base = FramePoseWorld(0);
  const Vec6 V = FrameVelocity(0);
  const Vec6 A = FrameProperAcceleration(0);
  truth_.base_linear_velocity = V.head<3>();
  truth_.base_angular_velocity = V.tail<3>();
  truth_.base_proper_acceleration = A.head<3>();
  truth_.base_angular_acceleration = A.tail<3>();
  time_ += dt;
  return Status::kOk;
}

void Plant::JointState(Eigen::Ref<VecX> q, Eigen::Ref<VecX> dq) const {
  const btMultiBody& mb = *bt_->mb;
  const auto& bodies = model_.bodies();
  for (BodyIndex b = 1; b < nb_; ++b) {
    if (bodies[b].kind == BodyJointKind::kMoving) {
      q[bodies[b].joint] = mb.getJointPos(b - 1);
      dq[bodies[b].joint] = mb.getJointVel(b - 1);
    }
  }
}

Transform Plant::FramePoseWorld(FrameIndex frame) const {
  const core::Frame& f = model_.frames()[frame];
  const Transform X_world_link{R_[f.body], c_[f.body]};
  return X_world_link * X_body_link_[f.body].Inverse() * f.X_body_frame;
}

Vec6 Plant::FrameVelocity(FrameIndex frame) const {
  const BodyIndex b = model_.frames()[frame].body;
  const Transform X = FramePoseWorld(frame);
  const Vec3 r = X.p - c_[b];
  Vec6 out;
  out.head<3>() = X.R.transpose() * (v_[b] + w_[b].cross(r));
  out.tail<3>() = X.R.transpose() * w_[b];
  return out;
}

Vec6 Plant::FrameProperAcceleration(FrameIndex frame) const {
  const BodyIndex b = model_.frames()[frame].body;
  const Transform X = FramePoseWorld(frame);
  const Vec3 r = X.p - c_[b];
  const Vec3 a = a_[b] + alpha_[b].cross(r) + w_[b].cross(w_[b].cross(r));
  Vec6 out;
  out.head<3>() = X.R.transpose() * (a - options_.gravity_world);
  out.tail<3>() = X.R.transpose() * alpha_[b];
  return out;
}

Vec6 Plant::BodyMomentumWorld(BodyIndex body) const {
  const btMultiBody& mb = *bt_->mb;
  btAlignedObjectArray<btVector3> omega;
  btAlignedObjectArray<btVector3> vel;
  omega.resize(nb_, btVector3(0, 0, 0));
  vel.resize(nb_, btVector3(0, 0, 0));
  mb.compTreeLinkVelocities(&omega[0], &vel[0]);
  const btTransform& X = bt_->colliders[body]->getWorldTransform();
  const Mat3 R = ToEigen(X.getBasis());
  const Vec3 c = ToEigen(X.getOrigin());
  const Vec3 w = R * ToEigen(omega[body]);
  const Vec3 v = R * ToEigen(vel[body]);
  const Mat3 I = R * inertia_diag_[body].asDiagonal() * R.transpose();
  Vec6 h;
  h.head<3>() = mass_[body] * v;
  h.tail<3>() = I * w + c.cross(mass_[body] * v);
  return h;
}

Vec3 Plant::BodyComWorld(BodyIndex body) const {
  return ToEigen(bt_->colliders[body]->getWorldTransform().getOrigin());
}

double Plant::MechanicalEnergy() const { return KineticEnergy() + PotentialEnergy(); }

double Plant::PotentialEnergy() const {
  double energy = 0.0;
  for (BodyIndex b = 0; b < nb_; ++b) {
    energy -= mass_[b] * options_.gravity_world.dot(BodyComWorld(b));
  }
  return energy;
}

double Plant::KineticEnergy() const {
  const btMultiBody& mb = *bt_->mb;
  btAlignedObjectArray<btVector3> omega;
  btAlignedObjectArray<btVector3> vel;
  omega.resize(nb_, btVector3(0, 0, 0));
  vel.resize(nb_, btVector3(0, 0, 0));
  mb.compTreeLinkVelocities(&omega[0], &vel[0]);
  double energy = 0.0;
  for (BodyIndex b = 0; b < nb_; ++b) {
    const Vec3 w = ToEigen(omega[b]);  // link coordinates: the inertia is diagonal there
    const Vec3 v = ToEigen(vel[b]);
    energy += 0.5 * (mass_[b] * v.squaredNorm() + w.dot(inertia_diag_[b].cwiseProduct(w)));
  }
  return energy;
}

}  // namespace wbe::sim
