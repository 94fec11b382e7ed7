// Ipopt 3.11's own clocks, replaced for every user of this library (sq-grasp's solver).
//
// Ipopt times every task it runs (function evaluations, each KKT factorisation and back-solve,
// the line search, ...) with TimedTask, and every Start/End reads Ipopt::CpuTime() and
// Ipopt::SysTime(), each a getrusage system call. Version 3.11 has no option to turn this off
// (3.12's timing_statistics does), and on the small problems of sq-grasp (6 variables, ~35
// constraints) these calls were measured as about 40 % of the CPU time of a solve (perf, on this
// virtual machine where a system call is expensive). libipopt calls both through its PLT, so the
// definitions below take precedence (the dynamic linker finds libsq before libipopt). They only
// feed Ipopt's timing statistics, which sq-grasp does not read, and the max_cpu_time limit, left
// at its default (10^6 s), so the CPU time is approximated by the monotonic wall clock (read
// through the vDSO, no system call) and the system time is reported as zero.
#include <chrono>

namespace Ipopt {

double CpuTime() {
  static const auto t0 = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double SysTime() { return 0.0; }

}  // namespace Ipopt
