/* Dense linear algebra of pinadapt's generated C: row-major, no allocation, C99.

   Cholesky factorisation and solves (for symmetric positive definite matrices), Gaussian
   elimination with partial pivoting (LAPACK's dgesv, for the small systems NumPy solves the
   same way), triangular inverses, and the smallest eigenvalue of a symmetric matrix
   (Householder tridiagonalisation, then bisection on its Sturm sequence: G. H. Golub and
   C. F. Van Loan, Matrix Computations, 4th ed., 2013, sections 8.3 and 8.4). */

#include <math.h>
#include <string.h>

typedef long long pa_int;

/* out = A x for a symmetric n x n A, as sum_b x_b A[b, :] (contiguous rows: vectorisable
   without reassociating a sum). */
static void pa_symmetric_times(pa_int n, const double* restrict A, const double* restrict x,
                               double* restrict out) {
  pa_int a, b;
  for (a = 0; a < n; ++a) out[a] = 0.0;
  for (b = 0; b < n; ++b) {
    const double xb = x[b];
    const double* row = A + b * n;
    for (a = 0; a < n; ++a) out[a] += xb * row[a];
  }
}

/* A = R^T R with R upper triangular (row-major, n x n; R may be A), right-looking so that
   every inner loop runs along a row (vectorisable). 0: done; 1: A is not positive definite.
   Only the upper triangle of A is read. */
static int pa_cholesky(pa_int n, const double* A, double* R) {
  pa_int i, j, k;
  if (R != A)
    for (i = 0; i < n; ++i)
      for (j = i; j < n; ++j) R[i * n + j] = A[i * n + j];
  for (k = 0; k < n; ++k) {
    double* Rk = R + k * n;
    double pivot = Rk[k];
    if (!(pivot > 0.0)) return 1;
    pivot = sqrt(pivot);
    Rk[k] = pivot;
    for (j = k + 1; j < n; ++j) Rk[j] /= pivot;
    for (i = k + 1; i < n; ++i) {
      double* restrict Ri = R + i * n;
      const double* restrict Rk_ = Rk;
      const double f = Rk_[i];
      for (j = i; j < n; ++j) Ri[j] -= f * Rk_[j];
    }
  }
  for (i = 0; i < n; ++i)
    for (j = 0; j < i; ++j) R[i * n + j] = 0.0;
  return 0;
}

/* Solve R^T R X = B in place (R from pa_cholesky; B: n x m, row-major). */
static void pa_cholesky_solve(pa_int n, const double* R, double* B, pa_int m) {
  pa_int i, k, c;
  for (k = 0; k < n; ++k) { /* R^T y = b */
    double* restrict Bk = B + k * m;
    const double d = R[k * n + k];
    for (c = 0; c < m; ++c) Bk[c] /= d;
    for (i = k + 1; i < n; ++i) {
      double* restrict Bi = B + i * m;
      const double r = R[k * n + i];
      for (c = 0; c < m; ++c) Bi[c] -= r * Bk[c];
    }
  }
  for (k = n - 1; k >= 0; --k) { /* R x = y */
    double* restrict Bk = B + k * m;
    const double d = R[k * n + k];
    for (c = 0; c < m; ++c) Bk[c] /= d;
    for (i = 0; i < k; ++i) {
      double* restrict Bi = B + i * m;
      const double r = R[i * n + k];
      for (c = 0; c < m; ++c) Bi[c] -= r * Bk[c];
    }
  }
}

/* Solve R^T R x = b for one right-hand side (x may be b). */
static void pa_cholesky_solve1(pa_int n, const double* R, const double* b, double* x) {
  pa_int i, k;
  if (x != b) memcpy(x, b, sizeof(double) * (size_t)n);
  for (k = 0; k < n; ++k) {
    const double* Rk = R + k * n;
    const double xk = x[k] / Rk[k];
    x[k] = xk;
    for (i = k + 1; i < n; ++i) x[i] -= Rk[i] * xk;
  }
  for (i = n - 1; i >= 0; --i) {
    const double* Ri = R + i * n;
    double sum = x[i];
    for (k = i + 1; k < n; ++k) sum -= Ri[k] * x[k];
    x[i] = sum / Ri[i];
  }
}

/* Solve A X = B by Gaussian elimination with partial pivoting (A: n x n, destroyed; B: n x m,
   overwritten by X). 0: done; 1: A is singular. */
static int pa_lu_solve(pa_int n, double* A, double* B, pa_int m) {
  pa_int i, j, k, c;
  for (k = 0; k < n; ++k) {
    pa_int pivot = k;
    double best = fabs(A[k * n + k]);
    for (i = k + 1; i < n; ++i) {
      double a = fabs(A[i * n + k]);
      if (a > best) { best = a; pivot = i; }
    }
    if (!(best > 0.0)) return 1;
    if (pivot != k) {
      for (j = 0; j < n; ++j) { double t = A[k * n + j]; A[k * n + j] = A[pivot * n + j]; A[pivot * n + j] = t; }
      for (c = 0; c < m; ++c) { double t = B[k * m + c]; B[k * m + c] = B[pivot * m + c]; B[pivot * m + c] = t; }
    }
    for (i = k + 1; i < n; ++i) {
      double f = A[i * n + k] / A[k * n + k];
      if (f == 0.0) continue;
      for (j = k + 1; j < n; ++j) A[i * n + j] -= f * A[k * n + j];
      for (c = 0; c < m; ++c) B[i * m + c] -= f * B[k * m + c];
    }
  }
  for (i = n - 1; i >= 0; --i) {
    for (c = 0; c < m; ++c) {
      double sum = B[i * m + c];
      for (j = i + 1; j < n; ++j) sum -= A[i * n + j] * B[j * m + c];
      B[i * m + c] = sum / A[i * n + i];
    }
  }
  return 0;
}

/* The inverse of a lower-triangular L (n x n) into out (lower triangular). */
static void pa_lower_inverse(pa_int n, const double* L, double* out) {
  pa_int i, j, k;
  for (i = 0; i < n * n; ++i) out[i] = 0.0;
  for (j = 0; j < n; ++j) {
    out[j * n + j] = 1.0 / L[j * n + j];
    for (i = j + 1; i < n; ++i) {
      double sum = 0.0;
      for (k = j; k < i; ++k) sum -= L[i * n + k] * out[k * n + j];
      out[i * n + j] = sum / L[i * n + i];
    }
  }
}

/* Number of eigenvalues of the symmetric tridiagonal (d, e) below x (Sturm count). */
static pa_int pa_sturm_count(pa_int n, const double* d, const double* e2, double x) {
  pa_int i, count = 0;
  double q = 1.0;
  for (i = 0; i < n; ++i) {
    q = d[i] - x - (i > 0 ? e2[i - 1] / q : 0.0);
    if (q == 0.0) q = -1e-300; /* x at an eigenvalue of a leading block: count it */
    if (q < 0.0) ++count;
  }
  return count;
}

/* The smallest eigenvalue of the symmetric n x n matrix A (upper triangle read).
   work: at least n*n + 4*n doubles. NaN if A is not finite. */
static double pa_symmetric_min_eigenvalue(pa_int n, const double* A, double* work) {
  double* T = work;          /* n x n, reduced in place */
  double* d = T + n * n;     /* diagonal */
  double* e = d + n;         /* off-diagonal */
  double* v = e + n;         /* Householder vector */
  double* p = v + n;         /* T v, then the update vector */
  pa_int i, j, k;
  double lo, hi;
  for (i = 0; i < n; ++i)
    for (j = 0; j <= i; ++j) T[i * n + j] = T[j * n + i] = A[j * n + i];
  for (i = 0; i < n * n; ++i) {
    if (!isfinite(T[i])) return NAN;
  }
  for (k = 0; k + 2 < n; ++k) { /* zero column k below the subdiagonal */
    double alpha = 0.0, vnorm2, beta, vp;
    for (i = k + 1; i < n; ++i) alpha += T[i * n + k] * T[i * n + k];
    alpha = sqrt(alpha);
    if (alpha == 0.0) { e[k] = 0.0; continue; }
    if (T[(k + 1) * n + k] > 0.0) alpha = -alpha;
    for (i = 0; i <= k; ++i) v[i] = 0.0;
    v[k + 1] = T[(k + 1) * n + k] - alpha;
    for (i = k + 2; i < n; ++i) v[i] = T[i * n + k];
    vnorm2 = 0.0;
    for (i = k + 1; i < n; ++i) vnorm2 += v[i] * v[i];
    e[k] = alpha;
    if (vnorm2 == 0.0) continue;
    beta = 2.0 / vnorm2;
    /* trailing block B <- H B H with H = I - beta v v^T: B - v w^T - w v^T */
    for (i = k + 1; i < n; ++i) p[i] = 0.0;
    for (j = k + 1; j < n; ++j) { /* p = beta B v, B symmetric: by rows of B */
      const double* restrict Tj = T + j * n;
      double* restrict pp = p;
      const double vj = v[j];
      for (i = k + 1; i < n; ++i) pp[i] += vj * Tj[i];
    }
    for (i = k + 1; i < n; ++i) p[i] *= beta;
    vp = 0.0;
    for (i = k + 1; i < n; ++i) vp += v[i] * p[i];
    vp *= 0.5 * beta;
    for (i = k + 1; i < n; ++i) p[i] -= vp * v[i];
    for (i = k + 1; i < n; ++i) {
      double* restrict Ti = T + i * n;
      const double* restrict pp = p;
      const double* restrict vv = v;
      const double vi = v[i], pi = p[i];
      for (j = k + 1; j < n; ++j) Ti[j] -= vi * pp[j] + pi * vv[j];
    }
  }
  for (i = 0; i < n; ++i) d[i] = T[i * n + i];
  if (n >= 2) e[n - 2] = T[(n - 1) * n + (n - 2)];
  for (i = 0; i + 1 < n; ++i) e[i] = e[i] * e[i]; /* squares for the Sturm count */
  /* Gershgorin bounds, then bisection to the last bit */
  lo = d[0];
  hi = d[0];
  for (i = 0; i < n; ++i) {
    double r = (i > 0 ? sqrt(e[i - 1]) : 0.0) + (i + 1 < n ? sqrt(e[i]) : 0.0);
    if (d[i] - r < lo) lo = d[i] - r;
    if (d[i] + r > hi) hi = d[i] + r;
  }
  for (k = 0; k < 200; ++k) {
    double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    if (pa_sturm_count(n, d, e, mid) >= 1) hi = mid; else lo = mid;
  }
  return 0.5 * (lo + hi);
}
