#pragma once
// The property runner's cases: robots, tools, configurations, fixture stacks, start states and
// operator inputs, each drawn from the case's Rng alone (property.hpp says what a case holds).
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "rng.hpp"
#include "vfix/fixtures/constraint_block.hpp"
#include "vfix/fixtures/fixture.hpp"
#include "vfix/kinematics/robot_model.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix::reliability {

inline constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

enum RobotKind { kRetinal = 0, kThreeLink = 1, kPanda = 2, kRandomChain = 3 };
const char* robot_name(int k);

struct RobotPool {
  std::vector<RobotModel> shipped;  // retinal, three_link, panda
};
/// The shipped robots, loaded from data_dir/urdf.
RobotPool load_pool(const std::string& data_dir);

/// A random serial chain: 1–8 moving joints of every type, coincident and aligned axes,
/// narrow, pinned and wide ranges, velocity limits over four decades.
RobotModel random_chain(Rng& rng);
/// A start state: inside the limits, on them, outside them or singular; `how` says which.
VecX start_state(const RobotModel& m, Rng& rng, std::string& how);

/// A fixture and how it was drawn.
struct Built {
  std::unique_ptr<Fixture> fixture;
  std::string description;
};
/// A random fixture of type `type` placed relative to the tool state s.
Built random_fixture(Rng& rng, int type, const ToolState& s, const std::string& label, bool hard);
/// Two or three hard fixtures that cannot hold together (plus whatever else is drawn).
void conflicting_stack(Rng& rng, const ToolState& s, std::vector<Built>& out);

CycleConfig random_config(Rng& rng, const RobotModel& m, bool nonlinear);
/// The operator input of one cycle; `valid` false when it has a NaN or an Inf.
OperatorInput random_input(Rng& rng, bool& valid, std::string& how);

/// True when Δq = 0 satisfies every hard block in the form the cycle uses and q is within
/// the limits: then an `infeasible` answer would be a misclassification.
bool zero_step_feasible(const CycleSolver& solver, const ToolState& s, const VecX& q,
                        std::vector<ConstraintBlock>& blocks);

}  // namespace vfix::reliability
