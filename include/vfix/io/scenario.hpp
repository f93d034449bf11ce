#pragma once
/// @file
/// Scenario files: a simulated surgical task in YAML (robot, control, driver, phases with
/// fixtures and operator input), parsed into plain structs and validated. The format is the
/// contract of `vfix run`; every key, its unit and its default are in docs/scenario-format.md.
/// The YAML parser (yaml-cpp) is private to the compiled part of the library.
///
/// Errors: every problem (a file that cannot be read, YAML that does not parse, an unknown or
/// duplicate key, a wrong type, a missing required key, NaN/Inf, an out-of-range value, a
/// joint that is not on the chain, a fixture that rejects its parameters) throws ScenarioError
/// with ONE line naming the file, the key path and what was expected, e.g.
///     scenario.yaml: phases[1].fixtures[0].epsilon: expected a positive number, got -1
/// Nothing that was given but wrong is replaced by a default.
///
/// Nothing here is real-time: all functions parse, validate and allocate.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "vfix/control/controller.hpp"
#include "vfix/control/frame_motion.hpp"
#include "vfix/control/operator_input.hpp"
#include "vfix/fixtures/fixture.hpp"
#include "vfix/fixtures/plane.hpp"
#include "vfix/fixtures/sphere.hpp"
#include "vfix/hardware/loopback_driver.hpp"
#include "vfix/kinematics/robot_model.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix {

/// A bad scenario: the message is "<file>: <key path>: <what was expected>, got <what>".
struct ScenarioError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

enum class FixtureType { dot, direction, line, spin, plane, sphere, rcm_cone, port_rcm };
/// The scenario's spelling: "dot", "direction", "line", "spin", "plane", "sphere", "rcm_cone",
/// "port_rcm".
std::string_view to_string(FixtureType t) noexcept;

/// One fixture of a phase, as written in the file (base frame, SI units). Only the fields of
/// `type` are meaningful; directions are already normalized.
struct FixtureSpec {
  FixtureType type = FixtureType::dot;
  std::string key_path;                  ///< e.g. "phases[1].fixtures[0]", for error messages
  Vec3 point = Vec3::Zero();             ///< dot, line, plane: a point; port_rcm: the port [m]
  Vec3 direction = Vec3::UnitZ();        ///< direction, line, spin (unit)
  Vec3 normal = Vec3::UnitZ();           ///< plane (unit; points to the forbidden side for below)
  PlaneSide side = PlaneSide::below;     ///< plane
  Vec3 center = Vec3::Zero();            ///< sphere [m]
  double radius = 0.0;                   ///< sphere R [m]
  SphereMode mode = SphereMode::inside;  ///< sphere
  double offset = 0.0;                   ///< sphere ε₆ of Eq. 15 [m]
  Vec3 apex = Vec3::Zero();              ///< rcm_cone P_t [m]
  Vec3 axis = Vec3::UnitZ();             ///< rcm_cone l̂_d (unit)
  double half_angle = 0.0;               ///< rcm_cone γ [rad]
  double epsilon = 0.0;                  ///< tolerance ε [m, or rad for direction and spin]
  double angle_epsilon = 0.0;            ///< rcm_cone δ of the cone angle [rad]
  FixtureOptions options;                ///< label (always set: given or generated), form, role, …
  // ---- moving frames ----
  std::string frame;  ///< the frame (Scenario::frames) its geometry is given in; empty: the base
};

/// `robot:`.
struct RobotSpec {
  std::string urdf;                ///< path, resolved against the scenario's directory
  std::string base;                ///< base link; empty: the URDF root
  std::string tip;                 ///< tip link (required)
  Vec3 tool_axis = Vec3::UnitZ();  ///< shaft direction in the tip frame (unit)
  Vec3 tip_offset = Vec3::Zero();  ///< tool tip in the tip link's frame [m]
  /// Initial joint positions by joint name, in file order [m or rad]; others start at 0.
  std::vector<std::pair<std::string, double>> q0;
};

/// `control:`.
struct ControlSpec {
  double rate_hz = 1000.0;               ///< control cycle rate [Hz]
  SolveMode solver = SolveMode::linear;  ///< linear (alias qp), nonlinear (alias nlopt), exact
  double position_weight = 1.0;          ///< c of the tip displacement [1/m²]
  double orientation_weight = 0.01;      ///< c of the rotation [1/rad²]
  double damping = 1e-8;                 ///< λ² added to the Hessian
  double velocity_scale = 1.0;           ///< fraction of the URDF velocity limits used, (0, 1]
  double step_norm_max = 0.0;            ///< ‖Δq‖ bound; 0: none
  double dead_band = 0.0;                ///< ‖Δq‖ below this is sent as zero
  double input_timeout_s = 0.03;         ///< operator-input watchdog [s]
  double state_timeout_s = 0.03;         ///< driver watchdog [s]
  // ---- redundancy and singularities ----
  /// control.joint_terms: the joint metric, posture pull, singularity damping and limit damper
  /// (CycleConfig's defaults); false: off (vfix::without_joint_terms).
  bool joint_terms = true;
  /// control.posture.weight: rate of the null-space pull toward the nominal posture [1/s].
  double posture_weight = CycleConfig{}.posture_weight;
  /// control.posture.nominal: joint → position [m or rad]; a joint not named: its start (q0).
  std::vector<std::pair<std::string, double>> posture_nominal;
  /// control.joint_weights: joint → weight of the joint metric [-]; a joint not named: 1.
  std::vector<std::pair<std::string, double>> joint_weights;
};

/// `driver:` (kind loopback, the only kind).
struct DriverSpec {
  LoopbackSettings loopback;  ///< faults included
};

/// One entry of `phases:`.
struct PhaseSpec {
  std::string name;
  std::string key_path;     ///< "phases[i]"
  double duration = 0.0;    ///< [s]
  std::int64_t cycles = 0;  ///< round(duration · rate_hz), ≥ 1
  std::vector<FixtureSpec> fixtures;
  InputSettings input;     ///< default: hold
  std::string input_path;  ///< kind file: the resolved CSV path
  // ---- moving frames ----
  std::string input_frame;  ///< input.frame: the input is in this frame's coordinates; empty: the base
};

/// One entry of `frames:`: a named frame and how it moves.
struct FrameSpec {
  std::string name;
  std::string key_path;  ///< "frames[i]"
  FrameMotionSettings motion;
  TrackerSettings tracker;  ///< `tracker:`; latency 0 and no noise when absent
};

struct Scenario {
  std::string file;       ///< as given (names the file in messages)
  std::string directory;  ///< relative paths are resolved against it
  int version = 1;        ///< vfix_scenario
  RobotSpec robot;
  ControlSpec control;
  DriverSpec driver;
  std::vector<PhaseSpec> phases;
  std::vector<FrameSpec> frames;  ///< `frames:` (moving frames), file order

  double dt() const noexcept { return 1.0 / control.rate_hz; }
  std::int64_t total_cycles() const noexcept;
  double total_duration() const noexcept;
};

/// Reads and validates a scenario file. @throws ScenarioError (see the file comment).
Scenario load_scenario(const std::string& path);
/// Parses scenario YAML text. @param file names it in messages; @param directory resolves
/// relative paths. @throws ScenarioError.
Scenario parse_scenario(const std::string& yaml, const std::string& file, const std::string& directory);

/// Loads the robot of `robot:` (URDF, base, tip) and checks `q0` against it (joint names on
/// the chain, values within the limits). @throws ScenarioError naming the file and
/// robot.urdf / robot.q0.<joint>.
RobotModel load_robot(const Scenario& scenario);
/// The initial joint positions (q0, zeros elsewhere) for `model` (from load_robot).
VecX initial_positions(const Scenario& scenario, const RobotModel& model);

/// Builds the fixture of a spec. @throws ScenarioError with the spec's key path if the
/// fixture rejects its parameters.
std::unique_ptr<Fixture> make_fixture(const Scenario& scenario, const FixtureSpec& spec);
/// All fixtures of a phase, in file order.
std::vector<std::unique_ptr<Fixture>> make_fixtures(const Scenario& scenario, const PhaseSpec& phase);
/// The FrameSetup of a phase: every scenario frame, each fixture's frame by its `frame:`.
FrameSetup make_frame_setup(const Scenario& scenario, const PhaseSpec& phase);
/// Index of the frame called `name` in Scenario::frames; kBaseFrame for an empty name.
int frame_index(const Scenario& scenario, const std::string& name);
/// The CycleConfig of `control:` and `robot:` (dt, mode, weights, tool axis, tip offset).
CycleConfig make_cycle_config(const Scenario& scenario);
/// The same with the per-joint settings resolved on `model` (from load_robot): joint weights,
/// and the nominal posture (the start pose where control.posture.nominal names no value).
/// @throws ScenarioError naming control.joint_weights.<joint> or control.posture.nominal.<joint>.
CycleConfig make_cycle_config(const Scenario& scenario, const RobotModel& model);
/// The ControllerSettings of `control:` (period, watchdogs, velocity scale).
ControllerSettings make_controller_settings(const Scenario& scenario);

/// Reads a CSV of per-cycle tip increments: a header row naming the columns dx, dy, dz, rx,
/// ry, rz (any order, no others), then one row per cycle [m, rad]. Returns 6×N. RFC 4180
/// quoting is accepted; blank lines and lines starting with '#' are skipped.
/// @throws std::invalid_argument naming the line and column that is wrong.
Matrix6X load_increments_csv(const std::string& path);
/// The input file of `input.kind: file`: per-cycle increments as load_increments_csv, or,
/// when the header has a column `t`, timestamped tip poses t [s], x, y, z [m] and optionally
/// rx, ry, rz (a rotation vector [rad], all three or none), times strictly increasing. Poses
/// are interpolated linearly at t₀ + k·dt and returned as the increments between those
/// samples (rotations as the rotation vector of R_{k+1}·R_kᵀ), so the recording plays at its
/// own speed at any rate. @param dt the control period [s]. @throws std::invalid_argument.
Matrix6X load_input_csv(const std::string& path, double dt);
/// The poses of a frame of kind file: columns t [s], x, y, z [m], qw, qx, qy, qz (a unit
/// quaternion, normalized), any order, no others, times strictly increasing; appended to
/// times and poses. @throws std::invalid_argument naming the line and column.
void load_frame_poses_csv(const std::string& path, std::vector<double>& times, std::vector<Pose>& poses);

}  // namespace vfix
