#pragma once
// The real-time tests' judge of a disturbed run: a gap this long between two cycles (or in a
// thread that should have been running) is the shared machine stalling it, a third of their
// 30 ms watchdog. Such a run checks only what holds under any load.
namespace vfix::test {

inline constexpr double kMachineStall = 0.010;  // [s]

}  // namespace vfix::test
