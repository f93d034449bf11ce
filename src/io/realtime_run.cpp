// The wall-clock run of a scenario (realtime_run.hpp): three threads.
//   input thread    the scripted operator: OperatorInputGenerator::open_loop() of the cycles
//                   k … k + 15, posted as an InputWindow at cycle k's turn (InputHandover);
//   control thread  RealtimeLoop with ScenarioHook: the phase's cycle solver, the moving frames
//                   at the time the step is reached (FrameTrack: the scripted motion through
//                   the tracker, with its latency and seeded noise), the input of the cycle
//                   (InputHandover::take), its closed-loop part from the tool state in the
//                   input's frame (OperatorInputGenerator::steer), the controller's cycle;
//   caller          takes the telemetry from the loop's ring in cycle order (next()).
#include "realtime_run.hpp"

#include "frame_track.hpp"

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

#include "vfix/control/input_handover.hpp"
#include "vfix/control/realtime_loop.hpp"
#include "vfix/problem/tool_probe.hpp"

namespace vfix::detail {
namespace {

/// Telemetry slots at most: the caller records a cycle in microseconds, so it is never more
/// than a few cycles behind; the slots only absorb its pauses (page faults, preemption).
constexpr std::int64_t kMaxTelemetrySlots = std::int64_t{1} << 14;

/// Which phase cycle k of the run belongs to; advance() walks k = 0, 1, 2, … in order.
class PhaseCursor {
 public:
  explicit PhaseCursor(const Scenario& s) : s_(s), end_(s.phases.front().cycles) {}
  /// True when cycle k begins a phase after the first (possibly skipping empty phases).
  bool advance(std::int64_t k) noexcept {
    bool switched = false;
    while (k >= end_ && phase_ + 1 < s_.phases.size()) {
      ++phase_;
      end_ += s_.phases[phase_].cycles;
      switched = true;
    }
    return switched;
  }
  std::size_t phase() const noexcept { return phase_; }

 private:
  const Scenario& s_;
  std::size_t phase_ = 0;
  std::int64_t end_;
};

/// The control thread's steps around each cycle (LoopHook; real-time). The frames and the
/// input are made here in the order of the simulated run's PhaseLoop, so both runs give the
/// cycle the same numbers (the tracker's noise is drawn in the same sequence).
class ScenarioHook final : public LoopHook {
 public:
  ScenarioHook(const RealtimeRunParts& parts, InputHandover& handover)
      : parts_(parts),
        handover_(handover),
        cursor_(parts.scenario),
        inputs_(parts.inputs),
        probe_(parts.model, parts.config),
        frames_(parts.scenario, parts.model.dof()),
        q_row_(parts.q0),
        current_(probe_.at(parts.q0)) {
    for (const auto& phase : parts.scenario.phases)
      input_frames_.push_back(frame_index(parts.scenario, phase.input_frame));
    inputs_.front().start(tool_in_input_frame());
  }

  void before_cycle(std::int64_t k, double target_s, const Mail<OperatorInput>&, OperatorInput& input,
                    double& input_time_s) noexcept override {
    if (cursor_.advance(k)) {  // as the simulated run between two phases
      parts_.controller.set_cycle_solver(&parts_.solvers[cursor_.phase()]);
      inputs_[cursor_.phase()].start(tool_in_input_frame());
    }
    if (!frames_.empty()) {  // the frames when the step is reached, as the tracker reports them
      frames_.advance(static_cast<double>(k + 1) * parts_.config.dt);
      parts_.solvers[cursor_.phase()].set_frames(frames_.reported());
    }
    OperatorInput open;
    handover_.take(k, target_s, open, input_time_s);
    input = inputs_[cursor_.phase()].steer(tool_in_input_frame(), open);
    input.frame = input_frames_[cursor_.phase()];
  }

  void after_cycle(const CycleTelemetry& tel) noexcept override {
    update_row_joints(tel, q_row_);
    probe_.probe(q_row_, current_);
  }

 private:
  /// The tool as the phase's input sees it: in its frame as the cycle knows that frame now.
  const ToolState& tool_in_input_frame() noexcept { return frames_.now_in(input_frames_[cursor_.phase()], current_); }

  RealtimeRunParts parts_;  // references into run_scenario()'s setup
  InputHandover& handover_;
  PhaseCursor cursor_;
  std::vector<OperatorInputGenerator> inputs_;  // the control thread's: steer() only
  ToolProbe probe_;
  FrameTrack frames_;              // the control thread's: what the cycle is given
  std::vector<int> input_frames_;  // per phase, the frame its input is in
  VecX q_row_;
  ToolState current_;  // the tool after the last cycle, as the simulated run's input sees it
};

/// The scripted operator's open-loop inputs of cycles 0, 1, 2, … (the input thread's generators).
class ScriptedOperator {
 public:
  explicit ScriptedOperator(const RealtimeRunParts& parts) : cursor_(parts.scenario), inputs_(parts.inputs) {}
  OperatorInput operator()(std::int64_t k) noexcept {
    cursor_.advance(k);
    return inputs_[cursor_.phase()].open_loop();
  }

 private:
  PhaseCursor cursor_;
  std::vector<OperatorInputGenerator> inputs_;
};

RealtimeSettings loop_settings(const Scenario& s, const RunOptions& options) {
  RealtimeSettings rs = options.realtime_settings;
  rs.max_cycles = s.total_cycles();
  rs.sample_capacity = static_cast<std::size_t>(std::max<std::int64_t>(1, s.total_cycles()));
  rs.telemetry_capacity = static_cast<std::size_t>(std::clamp<std::int64_t>(s.total_cycles(), 1, kMaxTelemetrySlots));
  return rs;
}

/// Grows the controller's failure-dump slots to every phase's QP now, so that switching phases
/// on the control thread allocates nothing (and its checks have passed once already).
void size_for_every_phase(Controller& ctl, std::vector<CycleSolver>& solvers) {
  for (auto& solver : solvers) ctl.set_cycle_solver(&solver);
  ctl.set_cycle_solver(&solvers.front());
}

}  // namespace

struct RealtimeRun::Impl {
  Impl(const RealtimeRunParts& p, const RunOptions& options)
      : parts(p),
        handover(p.config.dt),
        hook((size_for_every_phase(p.controller, p.solvers), p), handover),
        script(p),
        windows(p.scenario.total_cycles()),
        settings(loop_settings(p.scenario, options)),
        loop(p.controller, p.clock, settings),
        before_post(options.before_input_post),
        total(p.scenario.total_cycles()) {
    loop.set_hook(&hook);
    result.conflicting.reserve(FailureDump::kMaxConflicting);
    tel.measured = tel.command = p.q0;
  }

  void input_thread() noexcept {
    try {
      // The operator's thread is real-time too, just below the loop: a master device's is.
      if (settings.priority > 0)
        input_scheduling = apply_realtime_settings({.priority = std::max(1, settings.priority - 1)}).message;
      for (std::int64_t k = 1; k < total; ++k) {
        if (!handover.wait_turn(k, parts.clock)) return;
        if (before_post) before_post(k);
        handover.post(windows.window(k, script), parts.clock.now());
      }
    } catch (...) {
      input_error = std::current_exception();
    }
  }

  void stop_threads() {
    loop.stop();
    handover.stop();
    if (producer.joinable()) producer.join();
  }

  /// Waits for the next sample in the ring; false when the loop has ended and none is left.
  bool pop() {
    for (;;) {
      const bool ended = !loop.running();  // a sample pushed before the end is seen below
      if (loop.telemetry().try_pop(sample)) return true;
      if (ended) return false;
      parts.clock.sleep_until(parts.clock.now() + 0.25 * parts.config.dt);
    }
  }

  void fill_telemetry() {
    if (sample.cycle == 0) first_start = sample.time_s;
    tel.cycle = sample.cycle;
    tel.time_s = sample.time_s - first_start;
    tel.status = sample.status;
    tel.wrote = sample.wrote;
    tel.stale_input = sample.stale_input;
    tel.deadline_missed = sample.deadline_missed;
    tel.solve_time_s = sample.solve_time_s;
    tel.cycle_time_s = sample.cycle_time_s;
    tel.qp_iterations = sample.qp_iterations;
    tel.measured = sample.measured;
    tel.command = sample.command;
    result.conflicting.assign(sample.conflicting.begin(), sample.conflicting.begin() + sample.conflicting_count);
    result.conditioning = sample.conditioning;
    tel.result = &result;
  }

  RealtimeRunParts parts;
  InputHandover handover;
  ScenarioHook hook;
  ScriptedOperator script;
  InputWindowBuilder windows;
  RealtimeSettings settings;
  RealtimeLoop loop;
  std::function<void(std::int64_t)> before_post;
  std::int64_t total;
  std::thread producer;
  std::exception_ptr input_error;
  std::string input_scheduling;  // what the input thread got of its priority

  LoopSample sample;
  CycleTelemetry tel;
  CycleResult result;  // the conflict of the sample, for the phase recorder
  std::int64_t expected = 0;
  double first_start = 0.0;
};

RealtimeRun::RealtimeRun(const RealtimeRunParts& parts, const RunOptions& options)
    : impl_(std::make_unique<Impl>(parts, options)) {}

RealtimeRun::~RealtimeRun() { impl_->stop_threads(); }

void RealtimeRun::start() {
  Impl& m = *impl_;
  // Window 0 from this thread, before the loop runs; the input thread posts the later ones.
  m.handover.post(m.windows.window(0, m.script), m.parts.clock.now());
  m.producer = std::thread([&m] { m.input_thread(); });
  try {
    m.loop.start();
  } catch (...) {
    m.stop_threads();
    throw;
  }
}

const CycleTelemetry& RealtimeRun::next(OperatorInput& input) {
  Impl& m = *impl_;
  if (!m.pop())
    throw std::runtime_error("realtime run: the control loop ended before cycle " + std::to_string(m.expected));
  if (m.sample.cycle != m.expected)
    throw std::runtime_error("realtime run: cycle " + std::to_string(m.expected) +
                             " missing from the telemetry (the ring was full: " +
                             std::to_string(m.loop.telemetry().dropped()) + " samples dropped)");
  ++m.expected;
  m.fill_telemetry();
  input = m.sample.input;
  return m.tel;
}

void RealtimeRun::finish(RunReport& report) {
  Impl& m = *impl_;
  m.loop.wait();
  m.stop_threads();
  if (m.input_error) std::rethrow_exception(m.input_error);
  report.realtime = m.loop.stats();
  report.input_misses = m.handover.misses();
  report.scheduling = m.loop.scheduling().message;
  if (!m.input_scheduling.empty()) report.scheduling += "; input thread: " + m.input_scheduling;
}

}  // namespace vfix::detail
