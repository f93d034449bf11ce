// vfix run SCENARIO.yaml [options]: runs a scenario (docs/scenario-format.md) with
// run_scenario() (include/vfix/io/scenario_runner.hpp) and reports it: the trajectory CSV,
// the summary table or the JSON summary, failure dumps, warnings and progress on stderr.
// Exit 0 when the run completed, 1 when --strict found a held cycle or a violation, 2 for
// bad input.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "cli.hpp"
#include "commands.hpp"
#include "realtime_summary.hpp"
#include "run_summary.hpp"
#include "vfix/control/failure_dump.hpp"
#include "vfix/io/run_report_json.hpp"
#include "vfix/io/scenario_runner.hpp"

namespace vfix::tool {
namespace {

/// Failing cycles whose QP `--dump-failures` keeps (the first ones of the run).
constexpr int kMaxDumpedFailures = 1000;
/// SCHED_FIFO priority of a --realtime run (when permitted; refusals are reported).
constexpr int kRealtimePriority = 80;
/// Wall time after which a terminal gets a progress bar [s].
constexpr double kProgressAfter_s = 2.0;

const CommandSpec kRunSpec{
    "run",
    "SCENARIO.yaml [--out TRAJ.csv] [--html RUN.html] [--json] [--quiet] [--every N] [--progress] [--strict]\n"
    "       [--dump-failures DIR] [--realtime]",
    "Runs the scenario on the simulated loopback driver and prints a summary (format: docs/scenario-format.md).",
    {{"out", "TRAJ.csv", "write the trajectory CSV (one row per cycle, RFC 4180 quoting)"},
     {"html", "RUN.html", "write the viewer page: the run in 3-D with its time plots (docs/viewer.md)"},
     {"json", "", "print the summary as one JSON object on stdout"},
     {"quiet", "", "print no summary; with --json only the JSON (warnings still go to stderr)"},
     {"every", "N", "write every N-th cycle to the CSV (cycles 0, N, 2N, ...); the summary covers all"},
     {"progress", "", "draw a progress bar on stderr even when it is not a terminal"},
     {"strict", "", "exit 1 when any cycle held or a hard fixture was violated; unit slips are errors"},
     {"dump-failures", "DIR", "write each failing cycle's QP as DIR/cycle_<n>.json (vfix qp replays it)"},
     {"realtime", "",
      "run the controller on a wall-clock loop thread, the inputs from an input thread (the run takes its "
      "duration); report period, wake-up latency, deadline and input misses"}}};

void draw_progress(const RunProgress& p) {
  const int width = 30;
  const int filled = p.total > 0 ? static_cast<int>(width * p.cycle / p.total) : width;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, ' ');
  const int percent = p.total > 0 ? static_cast<int>(100 * p.cycle / p.total) : 100;
  std::fprintf(stderr, "\r[%s] %3d%%  %-20.20s", bar.c_str(), percent, std::string(p.phase).c_str());
  std::fflush(stderr);
}

/// The progress callback: always with --progress, else on a terminal once the run has taken
/// a few seconds (and never with --json or --quiet).
std::function<void(const RunProgress&)> progress_display(const Args& a, bool& drawn) {
  const bool forced = a.flag("progress");
  const bool terminal = !a.flag("quiet") && !a.flag("json") && isatty(STDERR_FILENO);
  if (!forced && !terminal) return {};
  return [forced, &drawn](const RunProgress& p) {
    if (!forced && !drawn && p.wall_s < kProgressAfter_s) return;
    drawn = true;
    draw_progress(p);
  };
}

void dump_failures(const std::string& dir, const RunReport& report) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw UsageError("--dump-failures: cannot create the directory '" + dir + "': " + ec.message());
  const auto written = write_failure_dumps((std::filesystem::path(dir) / "cycle_").string(), report.failures);
  const std::int64_t missed = report.counters.failures - static_cast<std::int64_t>(written.size());
  std::fprintf(stderr, "vfix run: --dump-failures: %zu failing cycles written to %s%s\n", written.size(), dir.c_str(),
               missed > 0 ? (" (" + std::to_string(missed) + " more not written: the first " +
                             std::to_string(kMaxDumpedFailures) + " are kept)")
                                .c_str()
                          : "");
}

/// --strict: the exit code and, when it fails, one line on stderr saying why.
int strict_verdict(const RunReport& r) {
  if (r.held_cycles == 0 && r.ok()) return 0;
  std::fprintf(stderr, "vfix run: --strict: %lld cycles held, %lld hard violations, %lld solver failures%s\n",
               static_cast<long long>(r.held_cycles), static_cast<long long>(r.hard_violations),
               static_cast<long long>(r.solver_failures), r.completed ? "" : ", the run did not complete");
  return 1;
}

RunOptions run_options(const Args& a, std::optional<CsvTrajectorySink>& csv, std::optional<TableTrajectorySink>& page,
                       TrajectoryTable& table, bool& progress_drawn) {
  RunOptions options;
  if (const auto every = a.value("every")) options.every = Args::parse_integer("every", *every, 1, 1'000'000'000);
  if (const auto out = a.value("out")) {
    try {
      csv.emplace(*out);
    } catch (const std::runtime_error& e) {
      throw UsageError(std::string("--out: ") + e.what());
    }
    options.sinks.push_back(&*csv);
  }
  if (a.value("html")) options.sinks.push_back(&page.emplace(table));
  options.progress = progress_display(a, progress_drawn);
  options.warning = [](const std::string& w) { std::fprintf(stderr, "vfix run: warning: %s\n", w.c_str()); };
  options.strict_units = a.flag("strict");
  if (a.value("dump-failures")) options.failure_capacity = kMaxDumpedFailures;
  return options;
}

}  // namespace

int cmd_run(const ArgList& args) {
  const Args a(args, kRunSpec);
  if (a.help()) {
    kRunSpec.print_help(stdout);
    return 0;
  }
  if (a.positional().size() != 1) throw UsageError("expected one scenario file: vfix run " + kRunSpec.synopsis);
  const Scenario s = load_scenario(a.positional()[0]);
  std::optional<CsvTrajectorySink> csv;
  std::optional<TableTrajectorySink> page;
  TrajectoryTable table;
  bool progress_drawn = false;
  RunOptions options = run_options(a, csv, page, table, progress_drawn);
  options.realtime = a.flag("realtime");
  options.realtime_settings = {.priority = kRealtimePriority, .lock_memory = true};
  const RunReport report = run_scenario(s, options);
  if (report.realtime && !a.flag("quiet"))
    std::fprintf(stderr, "vfix run: --realtime: %s\n", report.scheduling.c_str());
  if (const auto html = a.value("html")) write_html_page(*html, s, table, &report);
  if (!csv && !page && !a.flag("quiet") && !a.flag("json"))
    std::fprintf(stderr, "vfix run: note: no --out given, the trajectory is not written\n");
  if (progress_drawn) {
    draw_progress({report.cycles, report.cycles, "done", report.wall_s});
    std::fputc('\n', stderr);
  }
  if (const auto dir = a.value("dump-failures")) dump_failures(*dir, report);
  if (a.flag("json")) {
    const std::string json = run_report_to_json(report);
    std::cout << (report.realtime ? with_realtime_json(json, report) : json) << "\n";
  } else if (!a.flag("quiet"))
    print_run_summary(stdout, report);
  if (report.realtime && !a.flag("json") && !a.flag("quiet")) print_realtime_summary(stdout, report);
  return a.flag("strict") ? strict_verdict(report) : 0;
}

}  // namespace vfix::tool
