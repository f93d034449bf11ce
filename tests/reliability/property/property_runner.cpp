// vfix_property_runner: the randomized safety-property runner (see property.hpp).
//
//   vfix_property_runner [--seed S] [--count N] [--first I] [--case I] [--verbose]
//                        [--no-nonlinear] [--max-reports K] [--data DIR] [--dump-qp DIR]
//                        [--golden FILE]
//
// Exit 0: no violation; 1: at least one violation (each printed with its replay command);
// 2: bad command line or the shipped robots could not be loaded.
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "property.hpp"

namespace {

void usage(std::ostream& os) {
  os << "usage: vfix_property_runner [--seed S] [--count N] [--first I] [--case I] [--verbose]\n"
        "                            [--no-nonlinear] [--max-reports K] [--data DIR] [--dump-qp DIR]\n"
        "                            [--golden FILE]\n"
        "  --seed S        base seed (default 20181206); case i is drawn from (S, i) alone\n"
        "  --count N       number of cases (default 10000)\n"
        "  --first I       index of the first case (default 0)\n"
        "  --case I        replay case I alone, verbosely (= --first I --count 1 --verbose)\n"
        "  --verbose       describe every case and cycle\n"
        "  --no-nonlinear  do not draw SolveMode::nonlinear cases\n"
        "  --max-reports K violations printed in full (default 20)\n"
        "  --data DIR      directory holding urdf/*.urdf (default: the source tree's data/)\n"
        "  --dump-qp DIR   write the QP of every infeasible / solver_failure answer to a feasible cycle to DIR\n"
        "  --golden FILE   write every cycle's outcome (status, counters, dq, residuals) to FILE\n";
}

bool parse_int(const std::string& s, long long& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtoll(s.c_str(), &end, 10);
  return end != nullptr && *end == '\0' && out >= 0;
}

}  // namespace

int main(int argc, char** argv) {
  vfix::reliability::RunnerOptions opt;
#ifdef VFIX_SOURCE_DIR
  opt.data_dir = std::string(VFIX_SOURCE_DIR) + "/data";
#endif
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i], value;
    const auto eq = a.find('=');
    const bool has_eq = a.rfind("--", 0) == 0 && eq != std::string::npos;
    if (has_eq) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
    }
    auto need = [&](long long& out) {
      if (!has_eq) {
        if (i + 1 >= argc) return false;
        value = argv[++i];
      }
      return parse_int(value, out);
    };
    long long v = 0;
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--seed") {
      if (!need(v)) {
        std::cerr << "vfix_property_runner: --seed: expected a non-negative integer\n";
        return 2;
      }
      opt.seed = static_cast<std::uint64_t>(v);
    } else if (a == "--count") {
      if (!need(v)) {
        std::cerr << "vfix_property_runner: --count: expected a non-negative integer\n";
        return 2;
      }
      opt.count = v;
    } else if (a == "--first") {
      if (!need(v)) {
        std::cerr << "vfix_property_runner: --first: expected a non-negative integer\n";
        return 2;
      }
      opt.first = v;
    } else if (a == "--case") {
      if (!need(v)) {
        std::cerr << "vfix_property_runner: --case: expected a non-negative integer\n";
        return 2;
      }
      opt.first = v;
      opt.count = 1;
      opt.verbose = true;
    } else if (a == "--max-reports") {
      if (!need(v)) {
        std::cerr << "vfix_property_runner: --max-reports: expected a non-negative integer\n";
        return 2;
      }
      opt.max_reports = static_cast<int>(v);
    } else if (a == "--verbose") {
      opt.verbose = true;
    } else if (a == "--no-nonlinear") {
      opt.nonlinear = false;
    } else if (a == "--dump-qp") {
      if (!has_eq) {
        if (i + 1 >= argc) {
          std::cerr << "vfix_property_runner: --dump-qp: expected a directory\n";
          return 2;
        }
        value = argv[++i];
      }
      opt.dump_dir = value;
    } else if (a == "--golden") {
      if (!has_eq) {
        if (i + 1 >= argc) {
          std::cerr << "vfix_property_runner: --golden: expected a file\n";
          return 2;
        }
        value = argv[++i];
      }
      opt.golden_path = value;
    } else if (a == "--data") {
      if (!has_eq) {
        if (i + 1 >= argc) {
          std::cerr << "vfix_property_runner: --data: expected a directory\n";
          return 2;
        }
        value = argv[++i];
      }
      opt.data_dir = value;
    } else {
      std::cerr << "vfix_property_runner: unknown argument '" << argv[i] << "'\n";
      usage(std::cerr);
      return 2;
    }
  }
  vfix::reliability::RunSummary s;
  try {
    s = vfix::reliability::run_cases(opt, std::cout);
  } catch (const std::exception& e) {
    std::cerr << "vfix_property_runner: " << e.what() << '\n';
    return 2;
  }
  vfix::reliability::print_summary(opt, s, std::cout);
  return s.violation_count == 0 ? 0 : 1;
}
