/* Mirror descent on the log-det Bregman divergence of each body's pseudo-inertia (Wensing
   and Slotine 2020; Lee, Kwon and Park 2018), as bregman.py, in log-Cholesky coordinates.

   Values: gamma, 0, 0, 0, then Gamma^-1 (p x p; zero without the Euclidean term), each
   body's parameter indices (nb x 10), the pseudo-inertia basis J(e_a) flattened (10 x 16)
   and its left inverse (16 x 10). State: 10 log-Cholesky coordinates per body. */

#define PA_B_HEAD 4

static const double* pa_bregman_index(pa_ctx* c) { return VAL(PA_OFF_LAW) + PA_B_HEAD + NPAR * NPAR; }
static const double* pa_bregman_basis(pa_ctx* c) { return pa_bregman_index(c) + 10 * c->i[PA_NBODIES]; }

/* L (positive diagonal exp(z[0..3]), strictly lower z[4..9] row by row) of one body. */
static void pa_bregman_factor(const double* z, double* L) {
  static const int rows[6] = {1, 2, 2, 3, 3, 3}, cols[6] = {0, 0, 1, 0, 1, 2};
  int k;
  for (k = 0; k < 16; ++k) L[k] = 0.0;
  for (k = 0; k < 4; ++k) L[k * 4 + k] = exp(z[k]);
  for (k = 0; k < 6; ++k) L[rows[k] * 4 + cols[k]] = z[4 + k];
}

/* J(pi) of one body's 10 parameters: (pi @ basis) as 4 x 4. */
static void pa_pseudo_inertia(const double* basis, const double* pi, double* J) {
  int a, k;
  for (k = 0; k < 16; ++k) {
    double sum = 0.0;
    for (a = 0; a < 10; ++a) sum += pi[a] * basis[a * 16 + k];
    J[k] = sum;
  }
}

/* out = op(A) op(B) for 4 x 4 matrices, op the transpose where ta / tb is set (the same
   summation order for every variant). */
static void pa_mul4x(const double* A, int ta, const double* B, int tb, double* out) {
  const int ai = ta ? 1 : 4, ak = ta ? 4 : 1, bk = tb ? 1 : 4, bj = tb ? 4 : 1;
  int i, j, k;
  for (i = 0; i < 4; ++i)
    for (j = 0; j < 4; ++j) {
      double sum = 0.0;
      for (k = 0; k < 4; ++k) sum += A[i * ai + k * ak] * B[k * bk + j * bj];
      out[i * 4 + j] = sum;
    }
}

/* The metric (1/gamma) H + Gamma^-1 at the state (p x p), and each body's L, L^-1. */
static void pa_bregman_metric(pa_ctx* c, const double* z, double* metric, double* L, double* Linv) {
  const pa_int p = NPAR, nb = c->i[PA_NBODIES];
  const double* v = VAL(PA_OFF_LAW);
  const double gamma = v[0];
  const double* index = pa_bregman_index(c);
  const double* basis = pa_bregman_basis(c);
  pa_int body, a, b;
  double K[16], E[16], M[16], T[16];
  memcpy(metric, v + PA_B_HEAD, sizeof(double) * (size_t)(p * p));
  for (body = 0; body < nb; ++body) {
    double* Lb = L + 16 * body;
    double* Lib = Linv + 16 * body;
    pa_bregman_factor(z + 10 * body, Lb);
    pa_lower_inverse(4, Lb, Lib);
    pa_mul4x(Lib, 1, Lib, 0, K); /* J^-1 = L^-T L^-1 */
    for (b = 0; b < 10; ++b) {
      memcpy(E, basis + 16 * b, sizeof(E));
      pa_mul4x(K, 0, E, 0, T);
      pa_mul4x(T, 0, K, 0, M); /* K E_b K */
      for (a = 0; a < 10; ++a) {
        double h = 0.0;
        int k;
        for (k = 0; k < 16; ++k) h += basis[16 * a + k] * M[k];
        metric[(pa_int)index[10 * body + a] * p + (pa_int)index[10 * body + b]] += h / gamma;
      }
    }
  }
}

/* z_dot of every body that moves J = L L^T at J(pi_dot) (log_cholesky_rate). */
static void pa_bregman_state_rate(pa_ctx* c, const double* L, const double* Linv,
                                  const double* update, double* zdot) {
  static const int rows[6] = {1, 2, 2, 3, 3, 3}, cols[6] = {0, 0, 1, 0, 1, 2};
  const pa_int nb = c->i[PA_NBODIES];
  const double* index = pa_bregman_index(c);
  const double* basis = pa_bregman_basis(c);
  pa_int body;
  int a, i, j;
  double pi[10], J[16], T[16], S[16], Ldot[16];
  for (body = 0; body < nb; ++body) {
    const double* Lb = L + 16 * body;
    const double* Lib = Linv + 16 * body;
    double* out = zdot + 10 * body;
    for (a = 0; a < 10; ++a) pi[a] = update[(pa_int)index[10 * body + a]];
    pa_pseudo_inertia(basis, pi, J);
    pa_mul4x(Lib, 0, J, 0, T);
    pa_mul4x(T, 0, Lib, 1, S); /* L^-1 J L^-T */
    for (i = 0; i < 4; ++i)
      for (j = 0; j < 4; ++j) S[i * 4 + j] *= (i > j ? 1.0 : (i == j ? 0.5 : 0.0));
    pa_mul4x(Lb, 0, S, 0, Ldot);
    for (i = 0; i < 4; ++i) out[i] = S[i * 4 + i];
    for (a = 0; a < 6; ++a) out[4 + a] = Ldot[rows[a] * 4 + cols[a]];
  }
}

/* z_dot of the final update (after the modifications and the projection). */
static int pa_bregman_follow(pa_ctx* c, const double* z, const double* update, double* zdot) {
  const pa_int nb = c->i[PA_NBODIES];
  double *L, *Linv;
  pa_int body, mark = c->used;
  TAKE(L, 16 * nb);
  TAKE(Linv, 16 * nb);
  for (body = 0; body < nb; ++body) {
    pa_bregman_factor(z + 10 * body, L + 16 * body);
    pa_lower_inverse(4, L + 16 * body, Linv + 16 * body);
  }
  pa_bregman_state_rate(c, L, Linv, update, zdot);
  c->used = mark;
  return PA_OK;
}

/* out = G v, G = ((1/gamma) H + Gamma^-1)^-1 */
static int pa_bregman_gain_times(pa_ctx* c, const double* z, const double* v, double* out) {
  const pa_int p = NPAR, nb = c->i[PA_NBODIES];
  double *metric, *L, *Linv, *chol;
  pa_int mark = c->used;
  TAKE(metric, p * p);
  TAKE(chol, p * p);
  TAKE(L, 16 * nb);
  TAKE(Linv, 16 * nb);
  pa_bregman_metric(c, z, metric, L, Linv);
  memcpy(out, v, sizeof(double) * (size_t)p);
  if (pa_cholesky(p, metric, chol)) {
    if (pa_lu_solve(p, metric, out, 1)) { c->used = mark; return PA_E_SINGULAR; }
  } else {
    pa_cholesky_solve1(p, chol, out, out);
  }
  c->used = mark;
  return PA_OK;
}

/* theta_hat_dot = -G Y^T s (z_dot follows the final update: pa_bregman_follow). */
static int pa_bregman_rates(pa_ctx* c, const pa_law_input* in, const double* z, double* update) {
  pa_int a;
  int code = pa_bregman_gain_times(c, z, in->g, update);
  if (code) return code;
  for (a = 0; a < NPAR; ++a) update[a] = -update[a];
  return PA_OK;
}

/* theta = pi(L L^T) of the state (the bodies' entries of theta). */
static void pa_bregman_estimate(pa_ctx* c, const double* z, double* theta) {
  const pa_int nb = c->i[PA_NBODIES];
  const double* index = pa_bregman_index(c);
  const double* inverse = pa_bregman_basis(c) + 160;
  pa_int body;
  int a, k;
  double L[16], J[16];
  for (body = 0; body < nb; ++body) {
    pa_bregman_factor(z + 10 * body, L);
    pa_mul4x(L, 0, L, 1, J);
    for (a = 0; a < 10; ++a) {
      double sum = 0.0;
      for (k = 0; k < 16; ++k) sum += J[k] * inverse[k * 10 + a];
      theta[(pa_int)index[10 * body + a]] = sum;
    }
  }
}

/* The log-Cholesky coordinates of theta's bodies. PA_E_INERTIA: one is not consistent. */
static int pa_bregman_initial_state(pa_ctx* c, const double* theta, double* z) {
  const pa_int nb = c->i[PA_NBODIES];
  const double* index = pa_bregman_index(c);
  const double* basis = pa_bregman_basis(c);
  static const int rows[6] = {1, 2, 2, 3, 3, 3}, cols[6] = {0, 0, 1, 0, 1, 2};
  pa_int body;
  int a;
  double pi[10], J[16], L[16];
  for (body = 0; body < nb; ++body) {
    for (a = 0; a < 10; ++a) pi[a] = theta[(pa_int)index[10 * body + a]];
    pa_pseudo_inertia(basis, pi, J);
    if (pa_cholesky(4, J, L)) return PA_E_INERTIA; /* J = L L^T with L = R^T */
    for (a = 0; a < 4; ++a) z[10 * body + a] = log(L[a * 4 + a]);
    for (a = 0; a < 6; ++a) z[10 * body + 4 + a] = L[cols[a] * 4 + rows[a]];
  }
  return PA_OK;
}

/* d_psi(theta || theta_hat): `extra` holds, per body, J(theta) (16), log det J(theta) and
   whether the body is degenerate (its divergence infinite). */
static double pa_bregman_lyapunov(pa_ctx* c, const double* theta, const double* truth,
                                  const double* extra, const double* z) {
  const pa_int p = NPAR, nb = c->i[PA_NBODIES];
  const double* v = VAL(PA_OFF_LAW);
  double L[16], Linv[16], K[16];
  double divergence = 0.0;
  pa_int body, a;
  double* estimate;
  for (body = 0; body < nb; ++body)
    if (extra[18 * body + 17] != 0.0) return INFINITY;
  for (body = 0; body < nb; ++body) {
    const double* Jt = extra + 18 * body;
    double log_det_hat = 0.0, trace = 0.0;
    int i, j;
    pa_bregman_factor(z + 10 * body, L);
    pa_lower_inverse(4, L, Linv);
    pa_mul4x(Linv, 1, Linv, 0, K);
    for (i = 0; i < 4; ++i) log_det_hat += log(L[i * 4 + i]);
    log_det_hat = 2.0 * log_det_hat;
    for (i = 0; i < 4; ++i)
      for (j = 0; j < 4; ++j) trace += K[i * 4 + j] * Jt[j * 4 + i];
    divergence += log_det_hat - Jt[16] + trace - 4.0;
  }
  divergence = divergence / v[0];
  estimate = pa_take(c, p);
  if (!estimate) return NAN;
  for (a = 0; a < p; ++a) estimate[a] = theta[a];
  pa_bregman_estimate(c, z, estimate);
  {
    double* work = pa_take(c, 2 * p);
    if (!work) return NAN;
    divergence += pa_quadratic_term(p, 1, v + PA_B_HEAD, estimate, truth, work);
    c->used -= 2 * p;
  }
  c->used -= p;
  return divergence;
}
