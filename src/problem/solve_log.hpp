#pragma once
// What every solver call of a cycle adds to the result (iterations, status), and the time of
// the cycle's solve stages.
#include <chrono>

#include "vfix/problem/cycle_solver.hpp"
#include "vfix/solvers/qp_result.hpp"

namespace vfix::detail {

using Clock = std::chrono::steady_clock;

class SolveLog {
 public:
  /// Starts a cycle's log into `result` (counters reset by the caller).
  void begin(CycleResult& result) noexcept {
    result_ = &result;
    time_ = Clock::duration::zero();
  }
  /// Records solver outcome r; returns r.
  const QpResult& record(const QpResult& r) noexcept {
    result_->qp_status = r.status;
    result_->qp_iterations += r.iterations;
    ++result_->solves;
    return r;
  }
  /// Adds the time since t0, the start of a solve stage. The stage is timed whole, not each
  /// solver call in it: a clock read costs about 30 ns here, half a small QP's iteration, and
  /// the hold's cut rounds made six of them a cycle.
  void time_since(Clock::time_point t0) noexcept { time_ += Clock::now() - t0; }
  /// Time of the cycle's solve stages so far [s].
  double seconds() const noexcept { return std::chrono::duration<double>(time_).count(); }

 private:
  CycleResult* result_ = nullptr;
  Clock::duration time_{};
};

}  // namespace vfix::detail
