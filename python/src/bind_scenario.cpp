// vfix.load_scenario: a scenario file read and validated (include/vfix/io/scenario.hpp); its
// errors are vfix.Error with the one line `vfix run` prints (file, key path, what was expected).
#include <memory>
#include <string>

#include "bindings.hpp"
#include "convert.hpp"
#include "vfix/io/run_report_json.hpp"
#include "vfix/io/scenario.hpp"
#include "vfix/io/scenario_runner.hpp"
#include "vfix/io/trajectory.hpp"

namespace vfix::python {
namespace {

/// A finished run: the report as the dict of `vfix run --json`, and the trajectory as the
/// CSV's columns (numbers as float64 arrays, NaN where the CSV cell is empty; phase, status
/// and conflict as str arrays).
struct ScenarioRun {
  RunReport report;
  TrajectoryTable table;
};

py::dict summary(const ScenarioRun& run) {
  return py::module_::import("json").attr("loads")(run_report_to_json(run.report));
}

py::dict trajectory(const ScenarioRun& run) {
  const py::module_ np = py::module_::import("numpy");
  py::dict out;
  const TrajectoryTable& t = run.table;
  for (const std::string& name : run.report.columns) {
    const auto text = name == "phase"      ? &t.phase
                      : name == "status"   ? &t.status
                      : name == "conflict" ? &t.conflict
                                           : nullptr;
    if (text) {
      py::list words;
      for (const std::string& w : *text) words.append(name_str(w));
      out[name_str(name)] = np.attr("array")(words, py::arg("dtype") = "str");
    } else {
      const std::vector<double>& c = t.column(name);
      out[name_str(name)] = py::array_t<double>(static_cast<py::ssize_t>(c.size()), c.data());
    }
  }
  return out;
}

py::dict tracking_dict(const TrackingReport& t) {
  py::dict d;
  d["asked_path"] = t.asked_path;
  d["achieved_path"] = t.achieved_path;
  d["ratio"] = t.ratio();
  d["worst_angle"] = t.worst_angle;
  d["cycles_at_limit"] = t.cycles_at_limit;
  d["sigma_min"] = t.sigma_min;
  d["singular_cycles"] = t.singular_cycles;
  d["singular_at_start"] = t.singular_at_start;
  return d;
}

py::list phase_reports(const ScenarioRun& run) {
  py::list phases;
  for (const PhaseReport& p : run.report.phases) {
    py::list fixtures;
    for (const FixtureReport& f : p.fixtures) {
      py::dict d;
      d["label"] = name_str(f.label);
      d["type"] = std::string(to_string(f.type));
      d["hard"] = f.hard;
      d["allowance"] = f.allowance;
      d["max_residual"] = f.max_residual;
      d["initial_residual"] = f.initial_residual;
      d["final_residual"] = f.final_residual;
      d["violated_at_start"] = f.violated_at_start;
      d["violations"] = f.violations;
      d["epsilon"] = f.epsilon;
      d["frame"] = f.frame.empty() ? py::object(py::none()) : py::object(name_str(f.frame));
      fixtures.append(d);
    }
    py::dict d;
    d["name"] = name_str(p.name);
    d["cycles"] = p.cycles;
    d["fixtures"] = fixtures;
    d["tracking"] = tracking_dict(p.tracking);
    phases.append(d);
  }
  return phases;
}

/// The index of a phase given by index or name. @throws naming the phase and the file.
std::size_t phase_index(const Scenario& s, const py::handle& phase) {
  std::size_t index = s.phases.size();
  if (py::isinstance<py::str>(phase)) {
    const std::string name = phase.cast<std::string>();
    for (std::size_t i = 0; i < s.phases.size(); ++i)
      if (s.phases[i].name == name) index = i;
    if (index == s.phases.size()) fail("phase: no phase '" + name + "' in " + s.file);
  } else {
    const int i = to_int(phase, "phase");
    if (i < 0 || static_cast<std::size_t>(i) >= s.phases.size())
      fail("phase: expected an index in [0, " + std::to_string(s.phases.size()) + "), got " + std::to_string(i));
    index = static_cast<std::size_t>(i);
  }
  return index;
}

/// The fixtures of phase `index` (or name), built as the run builds them.
py::list phase_fixtures(const Scenario& s, const py::handle& phase) {
  py::list out;
  for (auto& f : make_fixtures(s, s.phases[phase_index(s, phase)])) out.append(std::shared_ptr<Fixture>(std::move(f)));
  return out;
}

std::shared_ptr<ScenarioRun> run(const py::handle& scenario, const py::handle& every, const py::handle& strict) {
  const std::shared_ptr<Scenario> s =
      py::isinstance<Scenario>(scenario)
          ? scenario.cast<std::shared_ptr<Scenario>>()
          : std::make_shared<Scenario>(load_scenario(to_string_arg(scenario, "scenario")));
  auto result = std::make_shared<ScenarioRun>();
  TableTrajectorySink sink(result->table);
  RunOptions options;
  options.sinks = {&sink};
  const int n = to_int(every, "every");
  if (n < 1) fail("every: expected an integer >= 1, got " + std::to_string(n));
  options.every = n;
  options.strict_units = to_bool(strict, "strict");
  {
    py::gil_scoped_release unlocked;
    result->report = run_scenario(*s, options);
  }
  return result;
}

}  // namespace

void bind_scenario(py::module_& m) {
  py::class_<Scenario, std::shared_ptr<Scenario>>(m, "Scenario", "A validated scenario file (docs/scenario-format.md)")
      .def_property_readonly("file", [](const Scenario& s) { return name_str(s.file); })
      .def_property_readonly("rate_hz", [](const Scenario& s) { return s.control.rate_hz; })
      .def_property_readonly("dt", &Scenario::dt)
      .def_property_readonly("total_cycles", &Scenario::total_cycles)
      .def_property_readonly("duration_s", &Scenario::total_duration)
      .def_property_readonly(
          "phases",
          [](const Scenario& s) {
            py::list names;
            for (const PhaseSpec& p : s.phases) names.append(name_str(p.name));
            return names;
          },
          "phase names, in order")
      .def(
          "load_robot", [](const Scenario& s) { return std::make_shared<RobotModel>(load_robot(s)); },
          "the robot of robot: (URDF, base, tip), q0 checked against it")
      .def(
          "initial_positions", [](const Scenario& s, const RobotModel& r) { return initial_positions(s, r); },
          py::arg("robot"), "robot.q0 as a vector (zeros elsewhere)")
      .def("fixtures", &phase_fixtures, py::arg("phase"), "the fixtures of a phase (index or name)")
      .def_property_readonly(
          "frames",
          [](const Scenario& s) {
            py::list names;
            for (const FrameSpec& f : s.frames) names.append(name_str(f.name));
            return names;
          },
          "names of the moving frames (frames:), in order: frame i of a FrameSetup")
      .def_property_readonly(
          "frame_motions",
          [](const Scenario& s) {
            py::list motions;
            for (const FrameSpec& f : s.frames) motions.append(py::cast(f.motion));
            return motions;
          },
          "the vfix.FrameMotion of each frame (frames: motion:), in order, for run(motions=); trackers left out")
      .def(
          "frame_setup",
          [](const Scenario& s, const py::handle& phase) {
            return make_frame_setup(s, s.phases[phase_index(s, phase)]);
          },
          py::arg("phase"), "the FrameSetup of a phase (index or name): which of its fixtures ride on which frame")
      .def(
          "input_frame",
          [](const Scenario& s, const py::handle& phase) {
            const int i = frame_index(s, s.phases[phase_index(s, phase)].input_frame);
            return i == kBaseFrame ? py::object(py::none()) : py::object(py::int_(i));
          },
          py::arg("phase"), "the frame index of a phase's input (None: the base), for step(frame=)")
      .def(
          "cycle_config", [](const Scenario& s) { return make_cycle_config(s, load_robot(s)); },
          "the CycleConfig of control: and robot: (joint weights and posture resolved on the robot)")
      .def("__repr__", [](const Scenario& s) { return "<vfix.Scenario " + s.file + ">"; });
  py::class_<ScenarioRun, std::shared_ptr<ScenarioRun>>(m, "ScenarioRun", "A finished vfix.run_scenario")
      .def_property_readonly("summary", &summary, "dict: the same as `vfix run --json`")
      .def_property_readonly("trajectory", &trajectory, "dict: CSV column name -> numpy array, CSV order")
      .def_property_readonly("phases", &phase_reports,
                             "per phase: name, cycles, fixtures (label, type, hard, allowance, max/initial/final "
                             "residual, violated_at_start, violations, epsilon, frame), tracking")
      .def_property_readonly(
          "ok", [](const ScenarioRun& r) { return r.report.ok(); }, "completed, no hard violation, no solver failure")
      .def_property_readonly("warnings", [](const ScenarioRun& r) { return r.report.warnings; })
      .def("__repr__", [](const ScenarioRun& r) {
        return "<vfix.ScenarioRun " + r.report.scenario + ", " + std::to_string(r.report.cycles) + " cycles>";
      });
  m.def("run_scenario", &run, py::arg("scenario"), py::kw_only(), py::arg("every") = 1, py::arg("strict") = false,
        "Runs a scenario file (or a vfix.Scenario) as `vfix run` does, without the GIL; `every`: keep every N-th "
        "cycle in the trajectory; `strict`: unit-slip warnings are errors");
  m.def(
      "load_scenario",
      [](const py::handle& path) { return std::make_shared<Scenario>(load_scenario(to_string_arg(path, "path"))); },
      py::arg("path"), "Reads and validates a scenario file; vfix.Error names the file, key and what was expected");
}

}  // namespace vfix::python
