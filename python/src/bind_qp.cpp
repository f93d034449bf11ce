// vfix.solve_qp: the dense active-set QP solver alone (include/vfix/solvers/active_set_qp.hpp),
//     minimize 1/2 x'Hx + g'x  s.t.  A x <= b,  E x = f,  lb <= x <= ub.
#include <limits>
#include <string>

#include "bindings.hpp"
#include "convert.hpp"
#include "vfix/solvers/active_set_qp.hpp"

namespace vfix::python {
namespace {

/// The outcome with the active set and the conflict as (kind, index) pairs.
struct QpSolution {
  QpResult result;
};

py::list constraints(const std::vector<ActiveConstraint>& list) {
  py::list l;
  for (const ActiveConstraint& c : list) l.append(py::make_tuple(std::string(to_string(c.kind)), c.index));
  return l;
}

/// Bounds: None is unbounded; NaN is refused, ±inf allowed.
VecX bound(const py::handle& obj, const char* name, Eigen::Index n, double none) {
  if (obj.is_none()) return VecX::Constant(n, none);
  VecX v = to_vector(obj, name, n, false);
  for (Eigen::Index i = 0; i < n; ++i)
    if (std::isnan(v[i])) fail(std::string(name) + "[" + std::to_string(i) + "]: expected a number or +-inf, got nan");
  return v;
}

/// Rows (A, b) or (E, f): both or neither.
std::pair<MatX, VecX> rows(const py::handle& a, const py::handle& b, const char* an, const char* bn, Eigen::Index n) {
  if (a.is_none() != b.is_none())
    fail(std::string(a.is_none() ? an : bn) + ": expected together with " + (a.is_none() ? bn : an) + ", got None");
  if (a.is_none()) return {MatX(0, n), VecX(0)};
  MatX am = to_matrix(a, an, -1, n);
  VecX bv = to_vector(b, bn, am.rows());
  return {std::move(am), std::move(bv)};
}

QpSolution solve_qp(const py::handle& H, const py::handle& g, const py::handle& A, const py::handle& b,
                    const py::handle& lb, const py::handle& ub, const py::handle& E, const py::handle& f) {
  const MatX h = to_matrix(H, "H", -1, -1);
  if (h.rows() != h.cols() || h.rows() == 0)
    fail("H: expected a square, non-empty array, got shape (" + std::to_string(h.rows()) + ", " +
         std::to_string(h.cols()) + ")");
  const Eigen::Index n = h.rows();
  if (!h.isApprox(h.transpose(), 1e-12)) fail("H: expected a symmetric matrix");
  const VecX gv = to_vector(g, "g", n);
  auto [am, bv] = rows(A, b, "A", "b", n);
  auto [em, fv] = rows(E, f, "E", "f", n);
  const double inf = std::numeric_limits<double>::infinity();
  QpProblem p(static_cast<int>(n), static_cast<int>(am.rows()), static_cast<int>(em.rows()));
  p.H = h;
  p.g = gv;
  p.A = am;
  p.b = bv;
  p.E = em;
  p.f = fv;
  p.m = static_cast<int>(am.rows());
  p.p = static_cast<int>(em.rows());
  p.lb = bound(lb, "lb", n, -inf);
  p.ub = bound(ub, "ub", n, inf);
  for (Eigen::Index i = 0; i < n; ++i)
    if (p.lb[i] > p.ub[i])
      fail("lb[" + std::to_string(i) + "]: expected <= ub[" + std::to_string(i) + "], got " + std::to_string(p.lb[i]) +
           " > " + std::to_string(p.ub[i]));
  ActiveSetQp solver(p.n, p.max_rows(), p.max_eq());
  return QpSolution{solver.solve(p)};
}

}  // namespace

void bind_qp(py::module_& m) {
  using S = QpSolution;
  py::class_<S>(m, "QpSolution", "Outcome of vfix.solve_qp")
      .def_property_readonly("status", [](const S& s) { return std::string(to_string(s.result.status)); })
      .def_property_readonly(
          "x", [](const S& s) { return VecX(s.result.x); }, "solution (meaningful when solved)")
      .def_property_readonly("objective", [](const S& s) { return s.result.objective; })
      .def_property_readonly("iterations", [](const S& s) { return s.result.iterations; })
      .def_property_readonly(
          "active", [](const S& s) { return constraints(s.result.active); },
          "working set: (kind, index) with kind inequality/equality/lower_bound/upper_bound")
      .def_property_readonly(
          "multipliers",
          [](const S& s) { return VecX(s.result.multipliers.head(static_cast<Eigen::Index>(s.result.active.size()))); },
          "one per active entry")
      .def_property_readonly(
          "conflict", [](const S& s) { return constraints(s.result.conflict); },
          "infeasible: the constraints that cannot hold together")
      .def("__repr__", [](const S& s) { return "<vfix.QpSolution " + std::string(to_string(s.result.status)) + ">"; });
  m.def("solve_qp", &solve_qp, py::arg("H"), py::arg("g"), py::arg("A") = py::none(), py::arg("b") = py::none(),
        py::arg("lb") = py::none(), py::arg("ub") = py::none(), py::kw_only(), py::arg("E") = py::none(),
        py::arg("f") = py::none(),
        "Solves min 1/2 x'Hx + g'x s.t. A x <= b, E x = f, lb <= x <= ub (dense dual active set)");
}

}  // namespace vfix::python
