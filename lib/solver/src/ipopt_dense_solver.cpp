#include "sq/solver/ipopt_dense_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

#include <Eigen/Dense>
#include <coin/HSLLoader.h>

// LAPACK (Fortran): Bunch-Kaufman factorisation of a symmetric indefinite matrix and its solve.
extern "C" {
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work, const int* lwork,
             int* info);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda, const int* ipiv,
             double* b, const int* ldb, int* info);
}

namespace sq {
namespace {

// The MA27 calling convention as Ipopt's Ma27TSolverInterface uses it (Fortran, 1-based indices,
// INFO of 20 integers): MA27AD analyses the pattern and returns the sizes of A and IW the
// factorisation needs (INFO(5), INFO(6)); MA27BD factorises the NZ values held at the start of A
// and reports the number of negative eigenvalues in INFO(15) and rank deficiency as IFLAG = 3;
// MA27CD solves in place. MA27CD is not told NZ, so the factors sit at the END of A (length LA):
//     A = [ values (NZ) | ... | L and D of LDL^T (N x N, column-major) | pivots (N) ].
long FactorLength(int n) { return static_cast<long>(n) * n + n; }
double* Factors(double* a, long la, int n) { return a + la - FactorLength(n); }

void DenseAnalyse(ipfint* n, ipfint* nz, const ipfint*, const ipfint*, ipfint*, ipfint*, ipfint*, ipfint*,
                  ipfint* nsteps, ipfint* iflag, ipfint*, double*, ipfint* info, double* ops) {
  for (int i = 0; i < 20; ++i) info[i] = 0;
  const long need = static_cast<long>(*nz) + FactorLength(*n);
  info[4] = static_cast<ipfint>(need);  // INFO(5): length of A
  info[5] = 1;                          // INFO(6): length of IW (unused)
  *nsteps = 1;
  *iflag = 0;
  *ops = 0.0;
}

void DenseFactor(ipfint* n_ptr, ipfint* nz_ptr, const ipfint* irn, const ipfint* icn, double* a, ipfint* la,
                 ipfint*, ipfint*, ipfint*, ipfint*, ipfint* maxfrt, ipfint*, ipfint*, double*, ipfint* info) {
  for (int i = 0; i < 20; ++i) info[i] = 0;
  const int n = *n_ptr, nz = *nz_ptr;
  const long need = static_cast<long>(nz) + FactorLength(n);
  if (*la < need) {
    info[0] = -4;  // A too small: Ipopt grows it and calls again
    info[1] = static_cast<ipfint>(need);
    return;
  }
  // Dense lower triangle (column-major), duplicates summed as MA27 does.
  double* f = Factors(a, *la, n);
  double* ipiv_store = f + static_cast<long>(n) * n;
  Eigen::Map<Eigen::MatrixXd> m(f, n, n);
  m.setZero();
  for (int k = 0; k < nz; ++k) {
    int i = irn[k] - 1, j = icn[k] - 1;
    if (i < 0 || j < 0 || i >= n || j >= n) continue;  // MA27 ignores out-of-range entries
    if (i < j) std::swap(i, j);
    m(i, j) += a[k];
  }
  // Bunch-Kaufman LDL^T (LAPACK dsytrf); the inertia of D is the matrix's (Sylvester).
  std::vector<int> ipiv(n);
  int lwork = -1, lapack_info = 0;
  double work_query = 0.0;
  const char uplo = 'L';
  dsytrf_(&uplo, &n, f, &n, ipiv.data(), &work_query, &lwork, &lapack_info);
  lwork = std::max(1, static_cast<int>(work_query));
  std::vector<double> work(lwork);
  dsytrf_(&uplo, &n, f, &n, ipiv.data(), work.data(), &lwork, &lapack_info);
  if (lapack_info < 0) {
    info[0] = -5;
    return;
  }
  // A pivot counts as zero only when it is (below the smallest normal number, i.e.) exactly zero,
  // as MA27 with its default CNTL(3) = 0 does. A threshold relative to the largest entry is wrong
  // for Ipopt's KKT systems: near the solution the barrier terms of active and inactive
  // constraints differ by 10^16 and more, so legitimate pivots fell below such a threshold, the
  // system was reported singular at every regularisation Ipopt tried (up to 10^19), and the solve
  // fell into the restoration phase (measured: 146 restoration iterations in 20 one-start solves,
  // none with MUMPS).
  int negative = 0, zero = 0;
  const double tiny = std::numeric_limits<double>::min();
  for (int k = 0; k < n;) {
    if (ipiv[k] > 0) {  // 1 x 1 block
      const double d = m(k, k);
      if (std::abs(d) <= tiny) ++zero;
      else if (d < 0.0) ++negative;
      k += 1;
    } else {  // 2 x 2 block [[a, b], [b, c]]: its eigenvalues' signs
      const double a11 = m(k, k), b = m(k + 1, k), c = m(k + 1, k + 1);
      const double det = a11 * c - b * b, tr = a11 + c;
      if (std::abs(det) <= tiny) {
        ++zero;
        if (tr < 0.0) ++negative;
      } else if (det < 0.0) {
        ++negative;
      } else if (tr < 0.0) {
        negative += 2;
      }
      k += 2;
    }
  }
  for (int i = 0; i < n; ++i) ipiv_store[i] = ipiv[i];
  *maxfrt = n;
  info[14] = negative;  // INFO(15)
  if (zero > 0 || lapack_info > 0) {
    info[0] = 3;  // rank deficient
    info[1] = n - std::max(zero, 1);
  }
}

void DenseSolve(ipfint* n_ptr, double* a, ipfint* la, ipfint*, ipfint*, double*, ipfint*, double* rhs, ipfint*,
                ipfint*, ipfint*, double*) {
  const int n = *n_ptr;
  const double* f = Factors(a, *la, n);
  const double* ipiv_store = f + static_cast<long>(n) * n;
  std::vector<int> ipiv(n);
  for (int i = 0; i < n; ++i) ipiv[i] = static_cast<int>(ipiv_store[i]);
  const char uplo = 'L';
  const int one = 1;
  int lapack_info = 0;
  dsytrs_(&uplo, &n, &one, f, &n, ipiv.data(), rhs, &n, &lapack_info);
}

void DenseInit(ipfint* icntl, double* cntl) {
  for (int i = 0; i < 30; ++i) icntl[i] = 0;
  for (int i = 0; i < 5; ++i) cntl[i] = 0.0;
}

}  // namespace

bool RegisterIpoptDenseSolver() {
  static std::once_flag once;
  std::call_once(once, [] { LSL_setMA27(&DenseAnalyse, &DenseFactor, &DenseSolve, &DenseInit); });
  return LSL_isMA27available() != 0;
}

}  // namespace sq
