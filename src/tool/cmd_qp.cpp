// vfix qp PROBLEM.json [--solver active-set|nlopt]: solves one QP from a file (format in
// include/vfix/solvers/qp_json.hpp) and prints the result as JSON on stdout.
// Exit 0 when a result was printed (whatever its status), 2 for bad input.
#include <iostream>

#include "cli.hpp"
#include "commands.hpp"
#include "vfix/solvers/active_set_qp.hpp"
#include "vfix/solvers/nlopt_sqp.hpp"
#include "vfix/solvers/qp_json.hpp"

namespace vfix::tool {
namespace {

const CommandSpec kQpSpec{"qp",
                          "PROBLEM.json [--solver active-set|nlopt]",
                          "Solves one QP from a file (e.g. a failure dump of vfix run) and prints the result as JSON.",
                          {{"solver", "NAME", "active-set (default) or nlopt"}}};

}  // namespace

int cmd_qp(const ArgList& argv) {
  const Args args(argv, kQpSpec);
  if (args.help()) {
    kQpSpec.print_help(stdout);
    return 0;
  }
  if (args.positional().size() != 1)
    throw UsageError("expected one PROBLEM.json, got " + std::to_string(args.positional().size()) + " arguments");
  const std::string solver = args.value("solver").value_or("active-set");
  if (solver != "active-set" && solver != "nlopt")
    throw UsageError("--solver: expected active-set or nlopt, got '" + solver + "'");

  const QpProblem problem = read_qp_json(args.positional()[0]);  // throws: exit 2, one line
  if (solver == "nlopt") {
    NloptSqp sqp(problem.n, problem.m, 0);
    std::cout << qp_result_to_json(sqp.solve(problem), 2) << "\n";
  } else {
    ActiveSetQp qp(problem.n, problem.m, problem.p);
    std::cout << qp_result_to_json(qp.solve(problem), 2) << "\n";
  }
  return 0;
}

}  // namespace vfix::tool
