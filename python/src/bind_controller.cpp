// vfix.Controller and vfix.Telemetry: the control loop (watchdogs, fault latch, limit checks)
// around a CycleSolver and a driver (include/vfix/control/controller.hpp).
#include <algorithm>
#include <string>

#include "bindings.hpp"
#include "controller_py.hpp"
#include "frame_series.hpp"

namespace vfix::python {
namespace {

/// One controller cycle as Python sees it: a copy (the controller reuses its telemetry).
struct PyTelemetry {
  CycleTelemetry t;
  std::vector<double> residuals;
  std::shared_ptr<const FixtureLabels> labels;
};

PyTelemetry snapshot(const CycleTelemetry& t, const std::shared_ptr<const FixtureLabels>& labels) {
  PyTelemetry p{t, {}, labels};
  const auto r = t.residuals();
  p.residuals.assign(r.begin(), r.end());
  p.t.result = nullptr;
  return p;
}

py::dict counters(const ControllerCounters& c) {
  py::dict d;
  d["cycles"] = c.cycles;
  d["writes"] = c.writes;
  d["motion"] = c.motion;
  d["holds"] = c.holds;
  d["silent"] = c.silent;
  d["stale_input"] = c.stale_input;
  d["stale_state"] = c.stale_state;
  d["rejected"] = c.rejected;
  d["failures"] = c.failures;
  d["failures_dumped"] = c.failures_dumped;
  d["read_errors"] = c.read_errors;
  d["write_errors"] = c.write_errors;
  d["deadline_misses"] = c.deadline_misses;
  d["reactivations"] = c.reactivations;
  return d;
}

/// `cycles` cycles with the same operator input, stamped fresh, without the GIL. With
/// frame_poses or motions, the cycle solver's frames are set to cycle k's before cycle k
/// (frame_series.hpp), the motions' at the cycle's start on the controller's clock + dt.
py::dict run(PyController& self, std::int64_t cycles, const py::handle& linear, const py::handle& angular,
             const py::handle& frame, const py::handle& frame_poses, const py::handle& frame_twists,
             const py::handle& motions) {
  if (cycles < 0) fail("cycles: expected a count >= 0, got " + std::to_string(cycles));
  const ControllerClaim claim(self);
  Controller& c = self.get();
  const OperatorInput input = operator_input(linear, angular, frame);
  CycleSolver& solver = c.cycle_solver();
  const double dt = solver.config().dt;
  FrameSeries frames(FrameArgs{frame_poses, frame_twists, motions}, cycles, solver.frame_count(), dt);
  const int n = static_cast<int>(c.limits().lower.size());
  const auto nf = static_cast<Eigen::Index>(self.labels()->names.size());
  const Eigen::Index count = static_cast<Eigen::Index>(cycles);
  VecX time(count), solve(count), wall(count);
  MatX measured(n, count), command(n, count);
  MatX res = MatX::Constant(nf, count, std::numeric_limits<double>::quiet_NaN());
  std::vector<ControlStatus> status(static_cast<std::size_t>(count));
  {
    py::gil_scoped_release unlocked;
    Eigen::Index k = 0, next = 0;
    c.run(
        cycles,
        [&](double t) {
          if (frames.given()) solver.set_frames(frames.at(next++, t + dt));
          return input;
        },
        [&](const CycleTelemetry& t) {
          time[k] = t.time_s;
          solve[k] = t.solve_time_s;
          wall[k] = t.cycle_time_s;
          measured.col(k) = t.measured;
          command.col(k) = t.command;
          const auto r = t.residuals();
          for (Eigen::Index i = 0; i < std::min<Eigen::Index>(nf, static_cast<Eigen::Index>(r.size())); ++i)
            res(i, k) = r[static_cast<std::size_t>(i)];
          status[static_cast<std::size_t>(k++)] = t.status;
        });
  }
  py::dict out, residuals;
  py::list words;
  for (ControlStatus s : status) words.append(py::str(std::string(to_string(s))));
  for (Eigen::Index i = 0; i < nf; ++i) residuals[self.labels()->names[static_cast<std::size_t>(i)]] = VecX(res.row(i));
  out["t"] = time;
  out["status"] = words;
  out["measured"] = MatX(measured.transpose());
  out["command"] = MatX(command.transpose());
  out["residuals"] = residuals;
  out["solve_time_s"] = solve;
  out["cycle_time_s"] = wall;
  frames.report(out);
  return out;
}

void bind_telemetry(py::module_& m) {
  using T = PyTelemetry;
  py::class_<T>(m, "Telemetry", "One controller cycle (a copy)")
      .def_property_readonly("cycle", [](const T& p) { return p.t.cycle; })
      .def_property_readonly("time_s", [](const T& p) { return p.t.time_s; })
      .def_property_readonly("status", [](const T& p) { return std::string(to_string(p.t.status)); })
      .def_property_readonly("cycle_status", [](const T& p) { return std::string(to_string(p.t.cycle_status)); })
      .def_property_readonly("wrote", [](const T& p) { return p.t.wrote; })
      .def_property_readonly("fresh_state", [](const T& p) { return p.t.fresh_state; })
      .def_property_readonly("stale_state", [](const T& p) { return p.t.stale_state; })
      .def_property_readonly("stale_input", [](const T& p) { return p.t.stale_input; })
      .def_property_readonly("deadline_missed", [](const T& p) { return p.t.deadline_missed; })
      .def_property_readonly("read_return", [](const T& p) { return std::string(to_string(p.t.read_return)); })
      .def_property_readonly("write_return", [](const T& p) { return std::string(to_string(p.t.write_return)); })
      .def_property_readonly("solve_time_s", [](const T& p) { return p.t.solve_time_s; })
      .def_property_readonly("cycle_time_s", [](const T& p) { return p.t.cycle_time_s; })
      .def_property_readonly("qp_iterations", [](const T& p) { return p.t.qp_iterations; })
      .def_property_readonly("measured", [](const T& p) { return VecX(p.t.measured); })
      .def_property_readonly("command", [](const T& p) { return VecX(p.t.command); })
      .def_property_readonly("residuals", [](const T& p) { return p.labels->dict_of(p.residuals); })
      .def("__repr__", [](const T& p) {
        return "<vfix.Telemetry cycle " + std::to_string(p.t.cycle) + " " + std::string(to_string(p.t.status)) + ">";
      });
}

}  // namespace

void bind_controller_class(py::module_& m) {
  bind_telemetry(m);
  py::class_<PyController>(m, "Controller",
                           "The control loop around a CycleSolver and a driver; runs on its own SimulatedClock "
                           "unless a clock is given")
      .def(py::init([](HardwareDriver& driver, PyCycleSolver& cycle, const py::object& settings, Clock* clock) {
             ControllerSettings s;
             s.period_s = cycle.solver().config().dt;
             if (!settings.is_none()) s = settings.cast<ControllerSettings>();
             return std::make_unique<PyController>(driver, cycle, s, clock);
           }),
           py::arg("driver"), py::arg("cycle"), py::arg("settings") = py::none(), py::arg("clock") = nullptr,
           py::keep_alive<1, 2>(), py::keep_alive<1, 3>(), py::keep_alive<1, 5>())
      .def("start",
           [](PyController& c) {
             const ControllerClaim claim(c);
             c.get().start();
           })
      .def("stop",
           [](PyController& c) {
             const ControllerClaim claim(c);
             c.get().stop();
           })
      .def("reactivate",
           [](PyController& c) {
             const ControllerClaim claim(c);
             return c.get().reactivate();
           })
      .def(
          "cycle",
          [](PyController& c, const py::handle& linear, const py::handle& angular, const py::object& input_time,
             const py::handle& frame) {
            const ControllerClaim claim(c);
            const double t = input_time.is_none() ? std::max(c.get().next_cycle_time(), c.clock().now())
                                                  : to_double(input_time, "input_time");
            return snapshot(c.get().cycle(operator_input(linear, angular, frame), t), c.labels());
          },
          py::kw_only(), py::arg("linear") = py::none(), py::arg("angular") = py::none(),
          py::arg("input_time") = py::none(), py::arg("frame") = py::none(),
          "One cycle with the operator's wanted motion (in moving frame `frame`, an index; None: the base; the "
          "frames are the cycle solver's set_frames); input_time [s] stamps the input (default: now, fresh)")
      .def(
          "run", &run, py::arg("cycles"), py::kw_only(), py::arg("linear") = py::none(),
          py::arg("angular") = py::none(), py::arg("frame") = py::none(), py::arg("frame_poses") = py::none(),
          py::arg("frame_twists") = py::none(), py::arg("motions") = py::none(),
          "`cycles` cycles with the same input, without the GIL: dict of per-cycle arrays. `frame_poses` "
          "(cycles, frame_count, 4, 4) and `frame_twists`, or `motions`, as in CycleSolver.run (the motions' time: the "
          "cycle's start on the controller's clock + dt): the cycle solver's frames (set_frames) before each cycle; "
          "they stay set after the run")
      .def_property_readonly("counters", [](PyController& c) { return counters(c.get().counters()); })
      .def_property_readonly("telemetry", [](PyController& c) { return snapshot(c.get().telemetry(), c.labels()); })
      .def_property_readonly("faulted", [](PyController& c) { return c.get().faulted(); })
      .def_property_readonly("running", [](PyController& c) { return c.get().running(); })
      .def_property_readonly("next_cycle_time", [](PyController& c) { return c.get().next_cycle_time(); })
      .def_property_readonly("last_command", [](PyController& c) { return VecX(c.get().last_command()); })
      .def_property_readonly("has_setpoint", [](PyController& c) { return c.get().has_setpoint(); })
      .def_property_readonly("settings", [](PyController& c) { return c.get().settings(); });
}

}  // namespace vfix::python
