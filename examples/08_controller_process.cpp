// vfix linked into a minimal controller process: three threads, as a robot controller has them.
//   - the control thread (vfix::RealtimeLoop): one cycle of Eq. (1) every period, on the wall
//     clock, with a floor virtual fixture (the tip stays above z = −1 mm);
//   - an input thread: tip increments from a haptic master, one message per cycle, each line
//     "dx dy dz [rx ry rz]" [m, rad], from stdin (paced at the control rate) or from UDP
//     datagrams on 127.0.0.1 (--udp PORT; paced by the sender);
//   - a logger thread: takes the telemetry ring and writes the CSV (tip by forward kinematics).
// When the messages stop, the controller's input watchdog holds the robot within 30 ms.
// The driver is the loopback simulation; docs/control.md says what to change for a real one.
//
//   awk 'BEGIN { for (i = 0; i < 500; i++) print 2e-6, 0, -4e-6 }' | vfix_example_08_controller_process
//   vfix_example_08_controller_process --udp 9870 --duration 10 --priority 80 --lock-memory
// Exit 0 when its checks held: every cycle logged, the floor never crossed, motion while the
// messages came and a hold after they stopped.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>

#include "example_support.hpp"
#include "vfix/control/realtime_loop.hpp"
#include "vfix/hardware/loopback_driver.hpp"

using namespace vfix;

namespace {

constexpr double kFloorZ = -1e-3;         // the floor fixture [m]
constexpr double kFloorEpsilon = 1e-5;    // its ε [m]
constexpr double kDrainAfterInput = 0.2;  // run on after the last message (the watchdog's hold) [s]

struct Options {
  double rate_hz = 1000.0;
  double duration_s = 0.0;  // 0: until the input ends (+ kDrainAfterInput)
  int udp_port = 0;         // 0: stdin
  int priority = 0;
  bool lock_memory = false;
  std::string csv = "controller_process.csv";
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + ": expected a value");
      return argv[++i];
    };
    if (a == "--rate")
      o.rate_hz = std::stod(value());
    else if (a == "--duration")
      o.duration_s = std::stod(value());
    else if (a == "--udp")
      o.udp_port = std::stoi(value());
    else if (a == "--priority")
      o.priority = std::stoi(value());
    else if (a == "--lock-memory")
      o.lock_memory = true;
    else if (a == "--csv")
      o.csv = value();
    else
      throw std::invalid_argument("unknown option " + a);
  }
  if (o.udp_port != 0 && o.duration_s <= 0.0) throw std::invalid_argument("--udp needs --duration");
  return o;
}

/// "dx dy dz [rx ry rz]" → an increment; false if the line does not hold three numbers.
bool parse_increment(const std::string& line, OperatorInput& in) {
  std::istringstream s(line);
  in = OperatorInput{};
  if (!(s >> in.linear.x() >> in.linear.y() >> in.linear.z())) return false;
  s >> in.angular.x() >> in.angular.y() >> in.angular.z();
  return true;
}

/// What the input thread did, for the checks.
struct InputLog {
  std::atomic<bool> ended{false};
  std::atomic<double> last_post_s{-1.0};
  long posts = 0;
};

void read_stdin(RealtimeLoop& loop, MonotonicClock& clock, double period, InputLog& log) {
  std::string line;
  OperatorInput in;
  double next = clock.now();
  while (std::getline(std::cin, line)) {
    if (!parse_increment(line, in)) continue;
    clock.sleep_until(next);  // a master streams one message per cycle
    next += period;
    const double t = clock.now();
    loop.input().post(in, t);
    log.last_post_s = t;
    ++log.posts;
  }
  log.ended = true;
}

void read_udp(RealtimeLoop& loop, MonotonicClock& clock, int port, const std::atomic<bool>& stop, InputLog& log) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // localhost only: no network exposure
  timeval timeout{0, 100'000};                    // wake up to notice `stop`
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    std::fprintf(stderr, "udp 127.0.0.1:%d: %s\n", port, std::strerror(errno));
    log.ended = true;
    return;
  }
  char buffer[256];
  OperatorInput in;
  while (!stop.load()) {
    const ssize_t n = recv(fd, buffer, sizeof buffer - 1, 0);
    if (n <= 0) continue;
    buffer[n] = '\0';
    if (!parse_increment(buffer, in)) continue;
    const double t = clock.now();
    loop.input().post(in, t);
    log.last_post_s = t;
    ++log.posts;
  }
  close(fd);
  log.ended = true;
}

/// What the logger saw, for the checks.
struct LoggerLog {
  long rows = 0, moved = 0, held_after_input = 0, rows_after_input = 0;
  double min_tip_z = 1e300;
  Vec3 first_tip = Vec3::Zero(), last_tip = Vec3::Zero();
};

/// @param watchdog_s input timeout + one period: later than that after the last message, every
///        cycle must hold
void log_telemetry(RealtimeLoop& loop, const RobotModel& robot, const std::string& path, double watchdog_s,
                   const std::atomic<bool>& stop, const InputLog& input, LoggerLog& log) {
  std::FILE* csv = std::fopen(path.c_str(), "w");
  if (csv == nullptr) throw std::runtime_error("cannot write " + path);
  std::fprintf(csv,
               "cycle,time_s,status,stale_input,deadline_missed,wakeup_latency_us,cycle_us,"
               "input_x,input_y,input_z,tip_x,tip_y,tip_z\n");
  LoopSample s;
  for (bool finished = false; !finished;) {
    finished = stop.load();  // one more drain after the loop has ended
    while (loop.telemetry().try_pop(s)) {
      const Vec3 tip = examples::state_at(robot, s.command.allFinite() ? s.command : s.measured).tip;
      std::fprintf(csv, "%lld,%.6f,%s,%d,%d,%.2f,%.2f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", static_cast<long long>(s.cycle),
                   s.time_s, std::string(to_string(s.status)).c_str(), s.stale_input, s.deadline_missed,
                   s.wakeup_latency_s * 1e6, s.cycle_time_s * 1e6, s.input.linear.x(), s.input.linear.y(),
                   s.input.linear.z(), tip.x(), tip.y(), tip.z());
      if (log.rows++ == 0) log.first_tip = tip;
      log.last_tip = tip;
      log.min_tip_z = std::min(log.min_tip_z, tip.z());
      if (s.status == ControlStatus::ok) ++log.moved;
      const double quiet_since = input.last_post_s.load() + watchdog_s;
      if (input.ended.load() && s.time_s > quiet_since) {
        ++log.rows_after_input;
        if (s.status == ControlStatus::hold && s.stale_input) ++log.held_after_input;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::fclose(csv);
}

}  // namespace

/// The checks that make this example a test; prints what failed.
bool checks_hold(const RealtimeStats& st, const LoggerLog& log, const InputLog& input) {
  bool ok = true;
  const auto check = [&ok](bool c, const char* what) {
    if (!c) std::printf("CHECK FAILED: %s\n", what);
    ok = ok && c;
  };
  check(static_cast<std::uint64_t>(log.rows) + st.telemetry_dropped == static_cast<std::uint64_t>(st.cycles),
        "every cycle logged or counted as dropped");
  check(log.min_tip_z >= kFloorZ - kFloorEpsilon - 1e-9, "the tip never went below the floor");
  if (input.posts > 0) check(log.moved > 0, "motion while the messages came");
  if (input.ended.load() && log.rows_after_input > 0)
    check(log.held_after_input == log.rows_after_input, "hold (input watchdog) after the messages stopped");
  return ok;
}

void print_summary(const RealtimeLoop& loop, const RealtimeStats& st, const LoggerLog& log, long posts) {
  std::printf("%s\n", loop.scheduling().message.c_str());
  std::printf("cycles %lld in %.3f s, %ld messages, %ld cycles moved; deadline misses %lld; telemetry dropped %llu\n",
              static_cast<long long>(st.cycles), st.wall_s, posts, log.moved,
              static_cast<long long>(st.deadline_misses), static_cast<unsigned long long>(st.telemetry_dropped));
  std::printf("period us: median %.2f p99 %.2f max %.2f\n", st.period_s.median * 1e6, st.period_s.p99 * 1e6,
              st.period_s.max * 1e6);
  std::printf("wake-up latency us: median %.2f p99 %.2f max %.2f\n", st.wakeup_latency_s.median * 1e6,
              st.wakeup_latency_s.p99 * 1e6, st.max_wakeup_latency_s * 1e6);
  std::printf("cycle time us: median %.2f p99 %.2f max %.2f\n", st.cycle_time_s.median * 1e6, st.cycle_time_s.p99 * 1e6,
              st.cycle_time_s.max * 1e6);
  const Vec3 d = log.last_tip - log.first_tip;
  std::printf("tip moved (%.1f, %.1f, %.1f) um; lowest z %.1f um (floor %.1f um)\n", d.x() * 1e6, d.y() * 1e6,
              d.z() * 1e6, log.min_tip_z * 1e6, kFloorZ * 1e6);
}

/// Runs until the duration has passed, or the input has ended and the watchdog has held.
void run_until_done(const Options& o, MonotonicClock& clock, const InputLog& input) {
  const double start = clock.now();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const double t = clock.now();
    if (o.duration_s > 0.0 ? t - start >= o.duration_s
                           : input.ended.load() && t - std::max(input.last_post_s.load(), start) >= kDrainAfterInput)
      return;
  }
}

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  const double period = 1.0 / o.rate_hz;
  // The robot, its fixture and the cycle of Eq. (1): a Cartesian tool above a floor.
  const RobotModel robot = examples::cartesian_tool(0.05, 1.0);
  std::vector<std::unique_ptr<Fixture>> fixtures;
  fixtures.push_back(std::make_unique<PlaneFixture>(Vec3(0, 0, kFloorZ), -Vec3::UnitZ(), PlaneSide::below,
                                                    kFloorEpsilon, FixtureOptions{.label = "floor"}));
  CycleConfig config;
  config.dt = period;
  CycleSolver cycle(robot, std::move(fixtures), config);
  // The driver, the clock, the controller and its loop (ros2_control's lifecycle: the loop's
  // start() configures and activates the driver, stop() deactivates it).
  LoopbackDriver driver(VecX::Zero(robot.dof()));
  MonotonicClock clock;
  Controller controller(driver, clock, cycle, ControllerSettings{.period_s = period});
  const std::size_t cycles_expected = static_cast<std::size_t>(std::max(o.duration_s, 1.0) * o.rate_hz) + 1000;
  RealtimeLoop loop(controller, clock,
                    {.priority = o.priority, .lock_memory = o.lock_memory, .sample_capacity = cycles_expected});

  InputLog input;
  LoggerLog logged;
  std::atomic<bool> stop_input{false}, stop_logger{false};
  loop.start();
  std::thread logger([&] {
    log_telemetry(loop, robot, o.csv, controller.settings().input_timeout_s + period, stop_logger, input, logged);
  });
  std::thread reader(o.udp_port != 0 ? std::thread([&] { read_udp(loop, clock, o.udp_port, stop_input, input); })
                                     : std::thread([&] { read_stdin(loop, clock, period, input); }));
  run_until_done(o, clock, input);
  loop.stop();
  stop_input = true;
  stop_logger = true;
  logger.join();
  reader.join();  // (stdin: the run ends only after EOF, or with --duration on a stream that ends)
  const RealtimeStats st = loop.stats();
  print_summary(loop, st, logged, input.posts);
  return checks_hold(st, logged, input) ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 2;
}
