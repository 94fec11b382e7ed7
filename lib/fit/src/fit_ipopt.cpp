// The Ipopt solve of the fitting problem (the paper's solver), through Ipopt's C++ TNLP interface.
// No constraints, only bounds; exact analytic gradient; Hessian by L-BFGS or the Gauss-Newton
// matrix 2 J^T J of the robustified residuals (FitOptions::solve.ipopt_hessian, chosen by measurement).
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <sstream>

#include "fit_problem.h"

namespace sq::internal {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class FitTnlp : public Ipopt::TNLP {
 public:
  explicit FitTnlp(const FitProblem& problem) : problem_(problem) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = kFitParameterCount;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = problem_.hessian == FitHessian::kGaussNewton ? n * (n + 1) / 2 : 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index, Number*, Number*) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = problem_.lower[i];
      x_u[i] = problem_.upper[i];
    }
    return true;
  }

  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = problem_.start[i];
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = EvaluateFit(problem_, Map(x), nullptr, nullptr);
    return std::isfinite(f);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    Update(x);
    // f = sum r~_i^2 (residuals already carry 1/sqrt(N)): grad = 2 J^T r~.
    const FitVector g = 2.0 * jacobian_.transpose() * residuals_;
    for (Index i = 0; i < n; ++i) grad[i] = g[i];
    return g.allFinite();
  }

  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override { return true; }

  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* rows, Index* cols, Number* values) override {
    Index k = 0;
    if (values == nullptr) {
      for (Index r = 0; r < n; ++r)
        for (Index c = 0; c <= r; ++c, ++k) {
          rows[k] = r;
          cols[k] = c;
        }
      return true;
    }
    Update(x);
    // Gauss-Newton: the second derivatives of the residuals are dropped (they vanish at a perfect
    // fit), which keeps the matrix positive semi-definite.
    const Eigen::Matrix<double, kFitParameterCount, kFitParameterCount> h =
        2.0 * obj_factor * jacobian_.transpose() * jacobian_;
    for (Index r = 0; r < n; ++r)
      for (Index c = 0; c <= r; ++c) values[k++] = h(r, c);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    solution_ = Map(x);
    objective_ = obj_value;
  }

  const FitVector& solution() const { return solution_; }
  double objective() const { return objective_; }

 private:
  static FitVector Map(const Number* x) { return Eigen::Map<const FitVector>(x); }

  // Residuals and Jacobian at x, computed once per point visited.
  void Update(const Number* x) {
    const FitVector v = Map(x);
    if (has_cache_ && v == cached_x_) return;
    EvaluateFit(problem_, v, &residuals_, &jacobian_);
    cached_x_ = v;
    has_cache_ = true;
  }

  const FitProblem& problem_;
  bool has_cache_ = false;
  FitVector cached_x_;
  Eigen::VectorXd residuals_;
  FitJacobian jacobian_;
  FitVector solution_ = FitVector::Zero();
  double objective_ = 0.0;
};

const char* ReturnStatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: return "Ipopt_Internal_Error";
  }
}

}  // namespace

SolveOutcome SolveWithIpopt(const FitProblem& problem) {
  // One application per thread, initialised once: building and initialising an
  // IpoptApplication (option registration, journal) costs more than a small solve.
  thread_local Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  SolveOutcome out;
  out.x = problem.start;
  if (Ipopt::IsNull(app)) {
    app = IpoptApplicationFactory();
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");  // no banner
    // Initialise from an empty stream: never read an "ipopt.opt" that happens to lie in the
    // current directory.
    std::istringstream no_options_file;
    if (app->Initialize(no_options_file) != Ipopt::Solve_Succeeded) {
      app = nullptr;
      out.status = "Ipopt_Initialize_Failed";
      return out;
    }
  }
  Ipopt::SmartPtr<Ipopt::OptionsList> opt = app->Options();
  opt->SetNumericValue("tol", problem.tolerance);
  opt->SetNumericValue("acceptable_tol", 100.0 * problem.tolerance);
  opt->SetIntegerValue("max_iter", problem.max_iterations);
  opt->SetStringValue("mu_strategy", "adaptive");
  opt->SetStringValue("hessian_approximation",
                      problem.hessian == FitHessian::kLbfgs ? "limited-memory" : "exact");
  // The KKT systems are 11 x 11: MUMPS needs no large workspace, scaling or reordering.
  opt->SetIntegerValue("mumps_mem_percent", 10);
  opt->SetIntegerValue("mumps_permuting_scaling", 0);
  opt->SetIntegerValue("mumps_scaling", 0);
  Ipopt::SmartPtr<FitTnlp> tnlp = new FitTnlp(problem);
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(tnlp);
  out.status = ReturnStatusName(status);
  if (Ipopt::IsValid(app->Statistics())) out.iterations = app->Statistics()->IterationCount();
  out.converged = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  // As the reference code does, a solve that stopped on a limit keeps its last iterate.
  const bool stopped_on_limit = status == Ipopt::Maximum_Iterations_Exceeded ||
                                status == Ipopt::Maximum_CpuTime_Exceeded ||
                                status == Ipopt::Search_Direction_Becomes_Too_Small;
  out.x = tnlp->solution();
  out.usable = (out.converged || stopped_on_limit) && out.x.allFinite();
  if (!out.usable) out.x = problem.start;
  out.cost = EvaluateFit(problem, out.x, nullptr, nullptr);
  return out;
}

}  // namespace sq::internal
