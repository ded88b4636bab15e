/* The gradient law of Slotine and Li (1987): theta_hat_dot = -Gamma Y^T s (gradient.py),
   and no adaptation (none.py). Values: -Gamma, Gamma^-1, Gamma (diagonals when diagonal). */

static void pa_gradient_rates(pa_ctx* c, const pa_law_input* in, double* update) {
  const pa_int p = NPAR;
  const double* minus = VAL(PA_OFF_LAW);
  pa_int a;
  if (!c->i[PA_GAMMA_FULL]) {
    for (a = 0; a < p; ++a) update[a] = minus[a] * in->g[a];
    return;
  }
  pa_symmetric_times(p, minus, in->g, update); /* -Gamma is symmetric */
}

/* out = Gamma v */
static void pa_gradient_gain_times(pa_ctx* c, const double* v, double* out) {
  const pa_int p = NPAR;
  const pa_int size = c->i[PA_GAMMA_FULL] ? p * p : p;
  const double* gamma = VAL(PA_OFF_LAW) + 2 * size;
  pa_int a;
  if (c->i[PA_GAMMA_FULL]) {
    pa_symmetric_times(p, gamma, v, out);
    return;
  }
  for (a = 0; a < p; ++a) out[a] = gamma[a] * v[a];
}

/* (theta - truth)^T A (theta - truth) / 2 for a symmetric A (its diagonal when !full);
   work: 2 p doubles. */
static double pa_quadratic_term(pa_int p, int full, const double* A, const double* theta,
                                const double* truth, double* work) {
  double out = 0.0;
  double* tilde = work;
  double* times = work + p;
  pa_int a;
  for (a = 0; a < p; ++a) tilde[a] = theta[a] - truth[a];
  if (full) {
    pa_symmetric_times(p, A, tilde, times);
  } else {
    for (a = 0; a < p; ++a) times[a] = A[a] * tilde[a];
  }
  for (a = 0; a < p; ++a) out += tilde[a] * times[a];
  return 0.5 * out;
}

static double pa_gradient_lyapunov(pa_ctx* c, const double* theta, const double* truth) {
  const pa_int p = NPAR;
  const int full = (int)c->i[PA_GAMMA_FULL];
  double* work = pa_take(c, 2 * p);
  double out;
  if (!work) return NAN;
  out = pa_quadratic_term(p, full, VAL(PA_OFF_LAW) + (full ? p * p : p), theta, truth, work);
  c->used -= 2 * p;
  return out;
}
