#pragma once
// The Python-side CycleSolver: the C++ solver plus the fixture labels (the keys of the result
// dictionaries), shared with the Controller binding.
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "convert.hpp"
#include "vfix/problem/cycle_solver.hpp"

namespace vfix::python {

/// Labels of a solver's fixtures as Python strings, index = fixture index, built once.
struct FixtureLabels {
  std::vector<py::object> names;
  /// Name of a CycleResult::conflicting / failed_fixture entry.
  py::object name_of(int index) const;
  /// {label: value} of one value per fixture.
  py::dict dict_of(const std::vector<double>& values) const;
};

/// Marks an object as in use by a call, so that a second call from another Python thread
/// while a loop runs without the GIL is a vfix.Error instead of a data race.
class UseFlag {
 public:
  class Claim {
   public:
    Claim(UseFlag& flag, const char* what) : flag_(flag) {
      if (flag_.busy_.exchange(true)) fail(std::string(what) + ": in use by a call in another thread");
    }
    ~Claim() { flag_.busy_ = false; }
    Claim(const Claim&) = delete;
    Claim& operator=(const Claim&) = delete;

   private:
    UseFlag& flag_;
  };

 private:
  std::atomic<bool> busy_{false};
};

class PyCycleSolver {
 public:
  PyCycleSolver(const RobotModel& robot, const py::handle& fixtures, const CycleConfig& config,
                const FrameSetup& frames = {});

  CycleSolver& solver() noexcept { return solver_; }
  const std::shared_ptr<const FixtureLabels>& labels() const noexcept { return labels_; }
  UseFlag in_use;
  std::vector<FrameState> frame_buffer;  ///< the frame states of the call in progress

 private:
  CycleSolver solver_;
  std::shared_ptr<const FixtureLabels> labels_;
};

/// What Python sees of one cycle: a copy of the CycleResult (the solver reuses its own).
struct PyCycleResult {
  CycleResult result;
  double cycle_time_s = 0.0;
  std::shared_ptr<const FixtureLabels> labels;
};

/// Operator input from optional `linear` / `angular` (None: zero) in the optional `frame` (None
/// or absent: the base). NaN passes through: the cycle answers invalid_input.
OperatorInput operator_input(py::handle linear, py::handle angular, py::handle frame = py::handle());

}  // namespace vfix::python
