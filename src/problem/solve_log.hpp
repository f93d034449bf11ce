#pragma once
// What every solver call of a cycle adds to the result: its time, iterations and status.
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
  /// Records solver outcome r of a call started at t0; returns r.
  const QpResult& record(const QpResult& r, Clock::time_point t0) noexcept {
    time_ += Clock::now() - t0;
    result_->qp_status = r.status;
    result_->qp_iterations += r.iterations;
    ++result_->solves;
    return r;
  }
  /// Solver time of the cycle so far [s].
  double seconds() const noexcept { return std::chrono::duration<double>(time_).count(); }

 private:
  CycleResult* result_ = nullptr;
  Clock::duration time_{};
};

}  // namespace vfix::detail
