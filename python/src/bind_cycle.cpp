// vfix.CycleConfig, vfix.CycleSolver, vfix.CycleResult, vfix.ToolState: one control cycle of
// Eq. (1) (include/vfix/problem/cycle_solver.hpp).
#include <algorithm>
#include <chrono>
#include <map>
#include <string>

#include "bindings.hpp"
#include "cycle_solver_py.hpp"
#include "fixture_clone.hpp"
#include "frame_series.hpp"
#include "frames_py.hpp"
#include "settings_class.hpp"
#include "vfix/problem/allowance.hpp"
#include "vfix/problem/tool_probe.hpp"

namespace vfix::python {
namespace {

std::vector<std::unique_ptr<Fixture>> copy_fixtures(const py::handle& fixtures) {
  if (!py::isinstance<py::iterable>(fixtures) || py::isinstance<py::str>(fixtures))
    fail("fixtures: expected a list of vfix fixtures, got " + describe(fixtures));
  std::vector<std::unique_ptr<Fixture>> out;
  std::map<std::string, std::size_t> seen;
  for (const py::handle f : fixtures) {
    const std::string who = "fixtures[" + std::to_string(out.size()) + "]";
    if (!py::isinstance<Fixture>(f))
      fail(who + ": expected a vfix fixture (vfix.Dot, vfix.Sphere, ...), got " + describe(f));
    const Fixture& fx = f.cast<const Fixture&>();
    const auto [it, fresh] = seen.emplace(fx.label(), out.size());
    if (!fresh)
      fail(who + ": label '" + fx.label() + "' is used by fixtures[" + std::to_string(it->second) +
           "] too; give each fixture its own label=");
    out.push_back(clone_fixture(fx));
  }
  return out;
}

std::shared_ptr<const FixtureLabels> labels_of(const CycleSolver& s) {
  auto l = std::make_shared<FixtureLabels>();
  for (int i = 0; i < s.fixture_count(); ++i) l->names.push_back(name_str(s.fixture(i).label()));
  return l;
}

/// The cycle at q: without a copy when q is a contiguous float64 vector of the right size.
/// `frames` None: the frames set last (set_frames), as the Controller's cycle.
PyCycleResult step(PyCycleSolver& self, const py::handle& q, const py::handle& linear, const py::handle& angular,
                   const py::handle& frame, const py::handle& frames) {
  const UseFlag::Claim claim(self.in_use, "CycleSolver");
  CycleSolver& s = self.solver();
  const int n = s.model().dof();
  const OperatorInput input = operator_input(linear, angular, frame);
  if (!frames.is_none()) frame_states(frames, s.frame_count(), self.frame_buffer);
  VecX copy;
  const double* data = nullptr;
  if (py::isinstance<py::array_t<double>>(q)) {
    const auto a = py::reinterpret_borrow<py::array>(q);
    if (a.ndim() == 1 && a.shape(0) == n && (a.flags() & py::array::c_style))
      data = static_cast<const double*>(a.data());
  }
  if (!data) {
    copy = to_vector(q, "q", n, false);
    data = copy.data();
  }
  const Eigen::Map<const VecX> qv(data, n);
  const auto t0 = std::chrono::steady_clock::now();
  const CycleResult& r = frames.is_none() ? s.step(qv, input) : s.step(qv, input, self.frame_buffer);
  const auto t1 = std::chrono::steady_clock::now();
  return PyCycleResult{r, std::chrono::duration<double>(t1 - t0).count(), self.labels()};
}

/// `cycles` cycles on an ideal loopback (q <- q + dq), without the GIL; per-cycle records.
/// With frame_poses or motions, cycle k is given the frames' states of cycle k (frame_series.hpp),
/// the motions' at start_time + (k + 1) dt.
py::dict run(PyCycleSolver& self, const py::handle& q0, int cycles, const py::handle& linear, const py::handle& angular,
             const py::handle& frame, const py::handle& frame_poses, const py::handle& frame_twists,
             const py::handle& motions, const py::handle& start_time) {
  const UseFlag::Claim claim(self.in_use, "CycleSolver");
  CycleSolver& s = self.solver();
  const int n = s.model().dof(), nf = s.fixture_count();
  if (cycles < 0) fail("cycles: expected a count >= 0, got " + std::to_string(cycles));
  VecX q = to_vector(q0, "q", n);
  const OperatorInput input = operator_input(linear, angular, frame);
  const double dt = s.config().dt, start = to_double(start_time, "start_time");
  if (!std::isfinite(start)) fail("start_time: expected a finite time [s], got " + describe(start_time));
  FrameSeries frames(FrameArgs{frame_poses, frame_twists, motions}, cycles, s.frame_count(), dt);
  MatX qs(n, cycles), tips(3, cycles), axes(3, cycles), res(nf, cycles);
  VecX solve(cycles), wall(cycles);
  std::vector<CycleStatus> status(static_cast<std::size_t>(cycles));
  {
    py::gil_scoped_release unlocked;
    for (int k = 0; k < cycles; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const CycleResult& r =
          frames.given() ? s.step(q, input, frames.at(k, start + static_cast<double>(k + 1) * dt)) : s.step(q, input);
      wall[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      q += r.dq;
      qs.col(k) = q;
      tips.col(k) = r.after.tip;
      axes.col(k) = r.after.axis;
      for (int i = 0; i < nf; ++i) res(i, k) = r.residuals[static_cast<std::size_t>(i)];
      solve[k] = r.solve_time_s;
      status[static_cast<std::size_t>(k)] = r.status;
    }
  }
  py::dict out, residuals;
  py::list names;
  for (CycleStatus c : status) names.append(py::str(std::string(to_string(c))));
  for (int i = 0; i < nf; ++i) residuals[self.labels()->names[static_cast<std::size_t>(i)]] = VecX(res.row(i));
  out["q"] = MatX(qs.transpose());
  out["tip"] = MatX(tips.transpose());
  out["axis"] = MatX(axes.transpose());
  out["status"] = names;
  out["residuals"] = residuals;
  out["solve_time_s"] = solve;
  out["cycle_time_s"] = wall;
  frames.report(out);
  return out;
}

/// Index of a fixture by label. @throws naming the label and the labels there are.
int fixture_index(PyCycleSolver& self, const py::handle& label) {
  const std::string want = to_string_arg(label, "label");
  CycleSolver& s = self.solver();
  std::string known;
  for (int i = 0; i < s.fixture_count(); ++i) {
    if (s.fixture(i).label() == want) return i;
    known += (i ? ", '" : "'") + s.fixture(i).label() + "'";
  }
  fail("label: no fixture '" + want + "' in this solver (its fixtures: " + (known.empty() ? "none" : known) + ")");
}

/// The tool at q as this solver's cycle sees it (its tip link, tip point and tool axis).
ToolState tool_state(PyCycleSolver& self, const py::handle& q) {
  CycleSolver& s = self.solver();
  ToolProbe probe(s.model(), s.config());
  return probe.at(to_vector(q, "q", s.model().dof()));
}

/// How far past epsilon the cycle's form lets the fixture end up at q (allowance.hpp).
double allowance(PyCycleSolver& self, const py::handle& label, const py::handle& q) {
  CycleSolver& s = self.solver();
  const int i = fixture_index(self, label);
  return fixture_allowance(s.fixture(i), tool_state(self, q), s.config());
}

py::dict conditioning_dict(const TaskConditioning& c) {
  py::dict d;
  d["sigma_min"] = c.sigma_min;
  d["sigma_max"] = c.sigma_max;
  d["weak_direction"] = Vec3(c.weak_direction);
  d["lost_directions"] = c.lost_directions;
  d["damping"] = c.damping;
  return d;
}

void bind_config(py::module_& m) {
  SettingsClass<CycleConfig> c(m, "CycleConfig", "Settings of one control cycle (see docs/cycle.md); SI units");
  c.real("dt", &CycleConfig::dt, "cycle period [s]")
      .custom(
          "mode", [](const CycleConfig& k) { return std::string(to_string(k.mode)); },
          [](CycleConfig& k, py::handle v) {
            k.mode = to_choice<SolveMode>(
                v, "CycleConfig.mode",
                {{"linear", SolveMode::linear}, {"nonlinear", SolveMode::nonlinear}, {"exact", SolveMode::exact}});
          },
          "'linear' (one QP), 'nonlinear' (NLopt SLSQP) or 'exact' (QP + cutting planes)")
      .real("position_weight", &CycleConfig::position_weight, "c of the tip displacement [1/m^2]")
      .real("orientation_weight", &CycleConfig::orientation_weight, "c of the rotation [1/rad^2]")
      .real("damping", &CycleConfig::damping, "lambda^2 added to the Hessian")
      .real("velocity_scale", &CycleConfig::velocity_scale, "fraction of the URDF velocity limits used, (0, 1]")
      .real("step_norm_max", &CycleConfig::step_norm_max, "bound on |dq|; <= 0: none")
      .real("dead_band", &CycleConfig::dead_band, "|dq| below this is sent as zero")
      .integer("tip_link", &CycleConfig::tip_link, "link index of the tool tip (RobotModel.links); -1: the chain's tip")
      .vec3("tip_point", &CycleConfig::tip_point, "tool tip in that link's frame [m] (the scenario's tip_offset)")
      .vec3("tool_axis", &CycleConfig::tool_axis, "shaft direction in the tip link's frame")
      .real("verify_tolerance", &CycleConfig::verify_tolerance, "slack of the verification [m]")
      .integer("exact_max_rounds", &CycleConfig::exact_max_rounds, "cutting-plane rounds in exact mode")
      .boolean("lazy_rows", &CycleConfig::lazy_rows, "facet rows generated lazily")
      .boolean("shell_band", &CycleConfig::shell_band, "tangent band for sphere surfaces (linear mode)")
      .boolean("warm_start", &CycleConfig::warm_start, "start from the previous cycle's active set")
      .real("exact_tolerance", &CycleConfig::exact_tolerance, "relative tolerance of the cutting planes")
      .real("second_order_tolerance", &CycleConfig::second_order_tolerance, "verification slack for 2nd-order terms")
      .real("recovery_min_progress", &CycleConfig::recovery_min_progress, "recovery slower than this is a conflict")
      .integer("verify_corrections", &CycleConfig::verify_corrections, "re-solves after a failed verification")
      .integer("verify_halvings", &CycleConfig::verify_halvings, "step halvings after the corrections")
      .integer("max_rounds", &CycleConfig::max_rounds, "cap on constraint-generation rounds per solve")
      .real("qp_feasibility_tolerance", &CycleConfig::qp_feasibility_tolerance, "QP feasibility tolerance [m or rad]")
      .real("nlopt_xtol_rel", &CycleConfig::nlopt_xtol_rel, "SLSQP relative tolerance on dq")
      .integer("nlopt_max_evaluations", &CycleConfig::nlopt_max_evaluations, "cap on SLSQP evaluations per cycle")
      .real("regularization", &CycleConfig::regularization, "weight of the joint metric relative to the task, (0, 1)")
      .custom(
          "joint_weights", [](const CycleConfig& k) { return VecX(k.joint_weights); },
          [](CycleConfig& k, py::handle v) { k.joint_weights = v.cast<VecX>(); },
          "w_k of the joint metric per moving joint (empty: all 1)")
      .real("posture_weight", &CycleConfig::posture_weight, "null-space pull toward posture_nominal [1/s]")
      .custom(
          "posture_nominal", [](const CycleConfig& k) { return VecX(k.posture_nominal); },
          [](CycleConfig& k, py::handle v) { k.posture_nominal = v.cast<VecX>(); },
          "nominal posture [m or rad] (empty: the middle of the limits)")
      .real("singular_threshold", &CycleConfig::singular_threshold,
            "sigma_min/sigma_max below which the step is damped")
      .real("singular_damping", &CycleConfig::singular_damping, "relative lambda^2 at sigma_min = 0")
      .real("limit_zone", &CycleConfig::limit_zone, "velocity-damper zone before each limit, fraction of the range")
      .boolean("exact_boundary_cuts", &CycleConfig::exact_boundary_cuts,
               "exact mode: a violated ball's cut where the QP's minimum on the ball lies (False: at v/|v|)")
      .boolean("lazy_bounds", &CycleConfig::lazy_bounds,
               "exact mode, warm from a ball's cut: bounds added once no row is violated, and with "
               "exact_boundary_cuts a ball whose remembered cut went stale starts without it (False: every "
               "bound and remembered row from the start)")
      .finish();
}

void bind_result(py::module_& m) {
  py::class_<ToolState>(m, "ToolState", "Tool tip, orientation, shaft axis and tip Jacobian (base frame)")
      .def_property_readonly(
          "tip", [](const ToolState& s) { return Vec3(s.tip); }, "tip position [m]")
      .def_property_readonly("rotation", [](const ToolState& s) { return Mat3(s.rotation); })
      .def_property_readonly(
          "axis", [](const ToolState& s) { return Vec3(s.axis); }, "unit shaft direction")
      .def_property_readonly("jacobian", [](const ToolState& s) { return Matrix6X(s.jacobian); });

  using R = PyCycleResult;
  py::class_<R>(m, "CycleResult", "One cycle's outcome (a copy: stays valid after the next step)")
      .def_property_readonly("status", [](const R& r) { return std::string(to_string(r.result.status)); })
      .def_property_readonly("ok", [](const R& r) { return r.result.status == CycleStatus::ok; })
      .def_property_readonly(
          "dq", [](const R& r) { return VecX(r.result.dq); }, "command increment (zero on hold)")
      .def_property_readonly(
          "residuals", [](const R& r) { return r.labels->dict_of(r.result.residuals); },
          "label -> true residual after the step [m or rad] (<= 0 satisfied)")
      .def_property_readonly("residuals_before",
                             [](const R& r) { return r.labels->dict_of(r.result.residuals_before); })
      .def_property_readonly(
          "conflicting",
          [](const R& r) {
            py::list l;
            for (int i : r.result.conflicting) l.append(r.labels->name_of(i));
            return l;
          },
          "labels of a conflict ('joint_limits', 'step_norm' for the limits)")
      .def_property_readonly("failed_fixture",
                             [](const R& r) {
                               return r.result.status == CycleStatus::verification_failed
                                          ? r.labels->name_of(r.result.failed_fixture)
                                          : py::object(py::none());
                             })
      .def_property_readonly("before", [](const R& r) { return r.result.before; })
      .def_property_readonly("after", [](const R& r) { return r.result.after; })
      .def_property_readonly("qp_status", [](const R& r) { return std::string(to_string(r.result.qp_status)); })
      .def_property_readonly("qp_iterations", [](const R& r) { return r.result.qp_iterations; })
      .def_property_readonly("rounds", [](const R& r) { return r.result.rounds; })
      .def_property_readonly("rows", [](const R& r) { return r.result.rows; })
      .def_property_readonly("solves", [](const R& r) { return r.result.solves; })
      .def_property_readonly("corrections", [](const R& r) { return r.result.corrections; })
      .def_property_readonly("halvings", [](const R& r) { return r.result.halvings; })
      .def_property_readonly(
          "conditioning", [](const R& r) { return conditioning_dict(r.result.conditioning); },
          "sigma_min, sigma_max [m/s], weak_direction, lost_directions, damping at q")
      .def_property_readonly("recovering", [](const R& r) { return r.result.recovering; })
      .def_property_readonly(
          "solve_time_s", [](const R& r) { return r.result.solve_time_s; },
          "the solve stage only: the mode's solver and its rounds [s]")
      .def_property_readonly(
          "cycle_time_s", [](const R& r) { return r.cycle_time_s; }, "the whole C++ step() [s]")
      .def("__repr__", [](const R& r) { return "<vfix.CycleResult " + std::string(to_string(r.result.status)) + ">"; });
}

}  // namespace

py::object FixtureLabels::name_of(int index) const {
  if (index == kJointLimits) return py::str("joint_limits");
  if (index == kStepNormBound) return py::str("step_norm");
  if (index < 0 || static_cast<std::size_t>(index) >= names.size()) return py::none();
  return names[static_cast<std::size_t>(index)];
}

py::dict FixtureLabels::dict_of(const std::vector<double>& values) const {
  py::dict d;
  for (std::size_t i = 0; i < values.size() && i < names.size(); ++i) d[names[i]] = py::float_(values[i]);
  return d;
}

PyCycleSolver::PyCycleSolver(const RobotModel& robot, const py::handle& fixtures, const CycleConfig& config,
                             const FrameSetup& frames)
    : solver_(robot, copy_fixtures(fixtures), config, frames), labels_(labels_of(solver_)) {
  frame_buffer.reserve(static_cast<std::size_t>(std::max(0, solver_.frame_count())));
}

OperatorInput operator_input(py::handle linear, py::handle angular, py::handle frame) {
  OperatorInput in;
  if (frame) in.frame = input_frame(frame);
  if (!linear.is_none()) in.linear = to_vector(linear, "linear", 3, false);
  if (!angular.is_none()) in.angular = to_vector(angular, "angular", 3, false);
  return in;
}

void bind_cycle(py::module_& m) {
  bind_config(m);
  bind_result(m);
  py::class_<PyCycleSolver>(m, "CycleSolver", "One control cycle of Eq. (1) over a robot and its fixtures")
      .def(py::init([](const RobotModel& robot, const py::handle& fixtures, const py::object& config,
                       const py::object& frames) {
             return std::make_unique<PyCycleSolver>(robot, fixtures,
                                                    config.is_none() ? CycleConfig{} : config.cast<CycleConfig>(),
                                                    frames.is_none() ? FrameSetup{} : frames.cast<FrameSetup>());
           }),
           py::arg("robot"), py::arg("fixtures"), py::arg("config") = py::none(), py::kw_only(),
           py::arg("frames") = py::none())
      .def("step", &step, py::arg("q"), py::kw_only(), py::arg("linear") = py::none(), py::arg("angular") = py::none(),
           py::arg("frame") = py::none(), py::arg("frames") = py::none(),
           "One cycle at joint positions q with the wanted tip displacement `linear` [m] and rotation "
           "vector `angular` [rad], in the base or in moving frame `frame` (an index; the frame's own motion "
           "is added). `frames`: one vfix.FrameState per moving frame (None: those of set_frames). Never raises "
           "for NaN or a bad pose: the status says invalid_input.")
      .def("run", &run, py::arg("q"), py::arg("cycles"), py::kw_only(), py::arg("linear") = py::none(),
           py::arg("angular") = py::none(), py::arg("frame") = py::none(), py::arg("frame_poses") = py::none(),
           py::arg("frame_twists") = py::none(), py::arg("motions") = py::none(), py::arg("start_time") = 0.0,
           "`cycles` cycles on an ideal loopback (q <- q + dq) with the same input each cycle, without the GIL: dict "
           "of per-cycle arrays q, tip, axis, status, residuals, solve_time_s, cycle_time_s. The frames: those of "
           "set_frames, or per cycle `frame_poses` (cycles, frame_count, 4, 4), each frame's pose in the base at "
           "t_k + dt, with `frame_twists` (cycles, frame_count, 6: linear [m/s] then angular [rad/s]; None: by "
           "differences of consecutive poses over dt), or `motions` (one vfix.FrameMotion per frame, cycle k "
           "given its state at start_time + (k + 1) dt [s]); the dict then holds the frame_poses and frame_twists "
           "used")
      .def(
          "set_frames",
          [](PyCycleSolver& self, const py::handle& frames) {
            const UseFlag::Claim claim(self.in_use, "CycleSolver");
            frame_states(frames, self.solver().frame_count(), self.frame_buffer);
            self.solver().set_frames(self.frame_buffer);
          },
          py::arg("frames"), "the frame states that step() without frames= (and a Controller's cycle) uses from now on")
      .def(
          "frame_pose",
          [](PyCycleSolver& self, int i) {
            if (i < 0 || i >= self.solver().frame_count())
              fail("frame_pose: expected an index in [0, " + std::to_string(self.solver().frame_count()) + "), got " +
                   std::to_string(i));
            return Eigen::Matrix4d(self.solver().frame_pose(i).matrix());
          },
          py::arg("i"), "frame i's pose at t + dt of the last cycle (4x4; identity before the first)")
      .def_property_readonly("frame_count", [](PyCycleSolver& s) { return s.solver().frame_count(); })
      .def("tool_state", &tool_state, py::arg("q"), "the tool at q (tip link, tip point, tool axis of the config)")
      .def("allowance", &allowance, py::arg("label"), py::arg("q"),
           "how far past epsilon the cycle's form of fixture `label` may end up, satisfied at q [m or rad]")
      .def_property_readonly("dof", [](PyCycleSolver& s) { return s.solver().model().dof(); })
      .def_property_readonly("labels", [](PyCycleSolver& s) { return py::list(py::cast(s.labels()->names)); })
      .def_property_readonly("config", [](PyCycleSolver& s) { return s.solver().config(); });
}

}  // namespace vfix::python
