#pragma once
/// @file
/// One control cycle of Eq. (1):
///     Δq* = argmin Σ_i c_i ‖J_i Δq − Δx_i^d‖²  (+ soft fixtures, + damping)
///           s.t.  hard fixtures (linear rows, norms, or cutting planes),
///                 q_min ≤ q + Δq ≤ q_max,  |Δq_k| ≤ q̇_max,k · dt,  ‖Δq‖ ≤ step_norm_max
/// then an independent verification of the step by forward kinematics.
/// The contract between the problem layer and the control layer.
///
/// The forms of the fixtures per mode, lazy facet rows and cutting planes, the recovery of a
/// fixture violated at q (never worse, as fast as the limits allow), conflicts (the fixtures
/// named from the QP's certificate), and the acceptance rule of the verification
/// (true residual ≤ max(stated linearization error + verify_tolerance +
/// second_order_tolerance, residual before)) are described in docs/cycle.md.

#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "vfix/fixtures/fixture.hpp"
#include "vfix/kinematics/kinematics.hpp"
#include "vfix/problem/frames.hpp"
#include "vfix/solvers/qp_problem.hpp"
#include "vfix/solvers/qp_result.hpp"

namespace vfix {

enum class SolveMode {
  linear,     ///< polyhedral form of every fixture: one QP
  nonlinear,  ///< norm constraints with NLopt SLSQP
  exact       ///< QP + tangent cutting planes until the nonlinear tolerance holds
};
/// "linear", "nonlinear", "exact" (a literal: data() is null-terminated).
std::string_view to_string(SolveMode m) noexcept;

enum class CycleStatus {
  not_run,
  ok,                   ///< Δq verified and sent
  dead_band,            ///< solution below the dead band: zero motion, not a fault
  infeasible,           ///< hard fixtures conflict: hold; conflicting fixtures named
  verification_failed,  ///< the step failed the FK check of a hard fixture or a limit: hold
  solver_failure,       ///< max iterations / numerical trouble: hold
  invalid_input         ///< NaN/Inf in q or in the operator input: hold
};
std::string_view to_string(CycleStatus s) noexcept;
/// True for every status that sends zero motion.
constexpr bool is_hold(CycleStatus s) noexcept { return s != CycleStatus::ok; }

/// What the operator asks for this cycle: the wanted tip displacement (Δx_p^d, m) and rotation
/// vector (Δx_r^d, rad) in the base frame.
struct OperatorInput {
  Vec3 linear = Vec3::Zero();
  Vec3 angular = Vec3::Zero();
  // ---- moving frames ----
  /// kBaseFrame, or a moving frame (FrameSetup): linear and angular are then in that frame's
  /// coordinates and the frame's own motion of the tip over the cycle is added, so that a zero
  /// input holds the tip still relative to the frame.
  int frame = kBaseFrame;
};

struct CycleConfig {
  double dt = 1e-3;  ///< cycle period [s]
  SolveMode mode = SolveMode::linear;
  double position_weight = 1.0;      ///< c for the tip displacement [1/m²]
  double orientation_weight = 0.01;  ///< c for the rotation [1/rad²]
  double damping = 1e-8;             ///< λ₀², added to the Hessian (λ₀²W_k/max W with the joint metric on)
  double velocity_scale = 1.0;       ///< fraction of the URDF velocity limits used
  double step_norm_max = 0.0;        ///< ‖Δq‖ bound; ≤ 0: none
  double dead_band = 0.0;            ///< ‖Δq‖ below this is sent as zero
  int tip_link = -1;                 ///< link index of the tool tip; −1: the chain's tip
  Vec3 tip_point = Vec3::Zero();     ///< tool tip in that link's frame [m]
  Vec3 tool_axis = Vec3::UnitZ();    ///< shaft direction in the tip link's frame
  double verify_tolerance = 1e-9;    ///< slack on hard-fixture residuals in verification [m]
  int exact_max_rounds = 20;         ///< cutting-plane rounds in exact mode
  // ---- extensions (problem layer); see docs/cycle.md ----
  /// Linear/exact modes: generate facet rows lazily (the most violated facet of each ball is
  /// appended and the QP resumed until none is violated). false: every facet row up front,
  /// i.e. the full polyhedral QP (same result; for tests and benchmarks).
  bool lazy_rows = true;
  /// Linear mode: a shell's outer side (sphere surface, Eq. 15) is the tangent plane at the
  /// current radial direction, ûᵀ(a + BΔq) ≤ r — with the inner side's, the paper's tangent
  /// band — instead of the facet polyhedron, whose error R(1/cos θ − 1) is far larger than
  /// the band for a sphere of radius R. The band's error is second order (d²/2R for a step d).
  bool shell_band = true;
  /// Start each cycle from the previous cycle's active rows (same order) and active bounds.
  bool warm_start = true;
  /// Cutting planes (exact mode, nonlinear-form fixtures, recovering fixtures, the step-norm
  /// bound) stop once ‖v‖ ≤ r·(1 + exact_tolerance) [-].
  double exact_tolerance = 1e-6;
  /// Verification slack for the second-order terms the linearization drops (the true residual
  /// after the step may exceed the linearized one by this much) [m or rad].
  double second_order_tolerance = 1e-8;
  /// A violated hard fixture that, with the other hard fixtures kept, can be brought back by
  /// less than this fraction of its required per-cycle rate is a conflict [-].
  double recovery_min_progress = 0.1;
  /// When a hard fixture fails verification only because of second-order terms, the
  /// fixture's blocks are tightened by the measured excess and the cycle re-solved, at most
  /// this many times, before the cycle holds with verification_failed.
  int verify_corrections = 2;
  /// Still failing after the corrections: the step is shortened (same direction) and verified
  /// again, at most this many times, before the cycle holds: halved, then to the fraction the
  /// failing residual's measured growth predicts to fit (at most half the last try). The zero
  /// step meets every hard fixture's rule and the second-order error of αΔq falls as α², so a
  /// shorter step passes where the full one did not (long periods, fast joints, tight
  /// tolerances).
  int verify_halvings = 4;
  /// Cap on constraint-generation rounds (QP resumes) per solve, all row kinds together.
  int max_rounds = 200;
  /// Absolute feasibility tolerance of the QP rows and bounds [m or rad].
  double qp_feasibility_tolerance = 1e-13;
  /// Nonlinear mode: relative tolerance on Δq of SLSQP [-].
  double nlopt_xtol_rel = 1e-10;
  /// Nonlinear mode: cap on SLSQP evaluations per cycle.
  int nlopt_max_evaluations = 500;
  // ---- redundancy and singularities (problem layer); see docs/cycle.md ----
  /// ε of the secondary objective ε·s·Σ_k W_k (Δq_k − Δq°_k)², W_k = w_k / d_k² with
  /// d_k = q̇_max,k · velocity_scale · dt: of the steps the task leaves free (its null space)
  /// the one with the least joint motion in units of each joint's speed, so metres and radians
  /// compare. s is the task's curvature along its weakest translational direction (σ_min of
  /// `TaskConditioning`, at least singular_threshold·σ_max), so the term costs that direction
  /// about ε of its motion, the others less; a held orientation (orientation_weight) that keeps
  /// the pitch and roll joints out of a translation weakens it further (0.057 % of the in-plane
  /// motion in the plane-VF test of the retinal robot). Smaller, the null space is held less
  /// firmly against λ₀² (`damping`); 0: off (no joint metric, posture or damping terms) [-].
  double regularization = 1.5e-5;
  /// w_k of the metric per moving joint (chain order), > 0; empty: all 1 [-].
  VecX joint_weights;
  /// Rate at which the null space is pulled toward posture_nominal [1/s], in [0, 1/dt]; 0: none.
  /// The target step Δq° = −posture_weight·dt·(q − q_nom) (capped at d_k) enters only through
  /// the regularization, so it moves what the task leaves free.
  double posture_weight = 0.5;
  /// Nominal posture per moving joint [m or rad]; empty: the middle of each joint's limits.
  VecX posture_nominal;
  /// A translational direction whose singular value σ (of J_v scaled by the joints' speeds) is
  /// below singular_threshold·σ_max is near-singular: the step is damped, λ² growing as σ_min
  /// falls (damped least squares), and the direction is reported lost [-].
  double singular_threshold = 0.02;
  /// ρ²: the damping λ² at σ_min = 0, relative to s [-].
  double singular_damping = 0.01;
  /// Width of the zone before each position limit in which a joint may approach the limit
  /// only in proportion to its distance (velocity damper), as a fraction of the joint's range;
  /// 0: the hard bound only [-].
  double limit_zone = 0.05;
  // ---- exact cut loop (problem layer); see docs/cycle.md ----
  /// Cuts placed where they end the loop soonest (false: every cut at v/‖v‖, which approach
  /// the ball over many rounds). A violated 3-D ball (the dot) is cut where the QP's minimum
  /// on it lies with the other active rows held (a 1-D secular equation,
  /// vfix/problem/ball_boundary.hpp): the next solve lands on the ball. A disk (the port RCM,
  /// a line) whose step slid along its active cut d gets a guard cut, the tangent 2√τ from d
  /// toward v (τ = exact_tolerance), whose corner with d lies within the tolerance; cuts at
  /// v/‖v‖ only halve their angle to d each round. A disk's boundary minimum was faster
  /// still but failed verification more often (docs/cycle.md). A 1-D ball's cut at v/‖v‖ is
  /// its boundary.
  bool exact_boundary_cuts = true;
  /// When the warm start holds a 3-D ball's cut, the rounds leave out the bounds it does not
  /// hold until no row is violated, then add those still violated (same result: the bounded
  /// problem's). Last cycle's cut is stale under a push in a new direction: the step slides
  /// along it into increment limits that the step onto the ball leaves, and each costs the
  /// resume a drop. With exact_boundary_cuts, a ball whose remembered cut was stale in the
  /// last solve also starts without it. Not while a block recovers (docs/cycle.md). false:
  /// every bound and remembered row from the first solve.
  bool lazy_bounds = true;
};

/// `config` without the joint terms (regularization, singular_threshold and limit_zone 0): the
/// objective of Eq. (1) as the paper states it, the null space left to the QP's vertex choice.
inline CycleConfig without_joint_terms(CycleConfig config) noexcept {
  config.regularization = 0.0;
  config.singular_threshold = 0.0;
  config.limit_zone = 0.0;
  return config;
}

/// How well the tip can follow a translation at a pose (CycleResult::conditioning).
struct TaskConditioning {
  /// Smallest singular value of the translational Jacobian with each joint at its full speed
  /// (in the joint metric): the tip speed reachable in the weakest direction [m/s]. A direction
  /// with σ ≤ 10⁻⁶·σ_max (no joint moves the tip in it: a planar arm's normal) is left out.
  double sigma_min = 0.0;
  double sigma_max = 0.0;              ///< the largest [m/s]
  Vec3 weak_direction = Vec3::Zero();  ///< unit tip direction of sigma_min (base frame)
  /// Directions below singular_threshold·sigma_max: damped, followed only in part (0 to 3).
  int lost_directions = 0;
  double damping = 0.0;  ///< λ² applied, relative to the task's largest curvature [-]
};

/// CycleResult::conflicting / failed_fixture entries that are not fixtures.
inline constexpr int kJointLimits = -1;    ///< the position limits or the increment limits
inline constexpr int kStepNormBound = -2;  ///< the ‖Δq‖ bound (CycleConfig::step_norm_max)

struct CycleResult {
  CycleStatus status = CycleStatus::not_run;
  VecX dq;                        ///< the command increment (zero on hold)
  ToolState before;               ///< tool state at q
  ToolState after;                ///< tool state at q + dq (true FK)
  std::vector<double> residuals;  ///< per fixture, true residual after the step
  std::vector<int> conflicting;   ///< fixture indices of a conflict (size = count)
  int qp_iterations = 0;
  int rounds = 0;             ///< constraint-generation / cutting-plane rounds
  double solve_time_s = 0.0;  ///< the solve stage only: the mode's solver and its rounds (docs/cycle.md)
  // ---- extensions (problem layer) ----
  /// verification_failed: index of the fixture whose check failed, or kJointLimits; else −1
  /// is also kJointLimits, so read it only for that status.
  int failed_fixture = kJointLimits;
  int rows = 0;                            ///< QP rows in use at the end of the solve
  int solves = 0;                          ///< QP/SQP solver calls this cycle (resumes included)
  int corrections = 0;                     ///< verification corrections (re-solves) this cycle
  int halvings = 0;                        ///< times the step was shortened to pass verification
  bool recovering = false;                 ///< some hard fixture was violated at q
  QpStatus qp_status = QpStatus::not_run;  ///< outcome of the last QP (or SQP) solve this cycle
  std::vector<double> residuals_before;    ///< per fixture, true residual at q
  // ---- redundancy and singularities ----
  TaskConditioning conditioning;  ///< at q, this cycle
};

class CycleSolver {
 public:
  /// Setup: sizes every workspace, validates the configuration and the fixtures.
  /// @throws std::invalid_argument with a clear message on bad configuration.
  CycleSolver(const RobotModel& model, std::vector<std::unique_ptr<Fixture>> fixtures, CycleConfig config);
  /// The same with fixtures on moving frames (frames.hpp); FrameSetup::fixture_frames names
  /// each fixture's frame, whose coordinates its geometry is given in.
  /// @throws std::invalid_argument also on a bad FrameSetup.
  CycleSolver(const RobotModel& model, std::vector<std::unique_ptr<Fixture>> fixtures, CycleConfig config,
              FrameSetup frames);
  ~CycleSolver();
  CycleSolver(CycleSolver&&) noexcept;
  CycleSolver& operator=(CycleSolver&&) noexcept;

  /// One cycle at joint positions q (size dof()) with the operator's wanted motion. Never
  /// throws; any hold (status != ok) sends Δq = 0. Real-time in linear and exact mode: no
  /// allocation. Nonlinear mode calls NLopt, which allocates: not real-time.
  /// The result stays valid until the next call.
  const CycleResult& step(const Eigen::Ref<const VecX>& q, const OperatorInput& input) noexcept;
  /// One cycle with the moving frames' states (one per FrameSetup::frames: the pose at t + dt
  /// and the twist). Every fixture on a frame is linearized, verified and reported against
  /// the frame at t + dt; "violated at q" is judged against the frame at t. A wrong count or
  /// a non-finite or non-orthonormal pose: invalid_input. Allocation-free as step(q, input).
  const CycleResult& step(const Eigen::Ref<const VecX>& q, const OperatorInput& input,
                          std::span<const FrameState> frames) noexcept;
  /// The frame registry the two-argument step uses (for a caller that cannot pass frames, as
  /// the Controller): copied, kept until the next call; before the first, every frame is at
  /// rest at the identity. A wrong count is ignored (the step then holds with invalid_input
  /// only if the frames given to it are bad). Real-time.
  void set_frames(std::span<const FrameState> frames) noexcept;
  /// Frame i's pose at t + dt of the last cycle (identity before the first).
  const Pose& frame_pose(int i) const noexcept;
  int frame_count() const noexcept;

  /// The QP of the last cycle (linear and exact modes), e.g. to dump a failing cycle as JSON.
  const QpProblem& last_problem() const noexcept;
  const RobotModel& model() const noexcept;
  const CycleConfig& config() const noexcept;
  int fixture_count() const noexcept;
  const Fixture& fixture(int i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vfix
