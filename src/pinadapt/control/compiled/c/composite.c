/* Composite adaptation (Slotine and Li, Automatica 1989), as composite.py: the filtered
   momentum-form prediction error, least squares with bounded-gain forgetting in the
   information matrix R = P^-1, change detection, filter restart and gain reset.

   Values: kappa, lambda_f, lambda_0, k_0, change threshold, hold [s], lambda(0), the filter's
   order K, then Gamma, Gamma^-1 and Gamma + rho_0 I (p x p each). State: W^j[Y_p | b_p] and
   W^j[Y_r | b_r] for j = 1..K (n x (p+1) each), W^j[tau] (n each), R (p x p, least squares
   only), monitor (5). */

#define PA_C_KAPPA 0
#define PA_C_LAMBDA 1
#define PA_C_FORGETTING 2
#define PA_C_MAX_GAIN 3
#define PA_C_THRESHOLD 4
#define PA_C_HOLD 5
#define PA_C_ORDER 7
#define PA_C_HEAD 8

/* The filter's order K. */
static pa_int pa_composite_order(pa_ctx* c) { return (pa_int)VAL(PA_OFF_LAW)[PA_C_ORDER]; }

/* Where W^K[tau] starts in the state: after the 2 K regressor filters and K - 1 torque ones. */
static pa_int pa_composite_tau_f(pa_ctx* c) {
  const pa_int k = pa_composite_order(c);
  return 2 * k * NV * (NPAR + 1) + (k - 1) * NV;
}

static const double* pa_composite_R(pa_ctx* c, const double* z) {
  const pa_int p = NPAR;
  if (c->i[PA_LEAST_SQUARES]) return z + pa_composite_tau_f(c) + NV;
  return VAL(PA_OFF_LAW) + PA_C_HEAD + p * p; /* Gamma^-1 */
}

/* The statistic of a prediction error of 1e-6 x the filtered torque (> 0). */
static double pa_composite_floor(pa_ctx* c, const double* tau_f) {
  const double* v = VAL(PA_OFF_LAW);
  double dot = 0.0;
  pa_int i;
  for (i = 0; i < NV; ++i) dot += tau_f[i] * tau_f[i];
  return v[PA_C_KAPPA] / v[PA_C_LAMBDA] * (1e-6 * 1e-6) * dot + 1e-300;
}

/* out = G v with G = P = R^-1 (least squares) or Gamma. */
static int pa_composite_gain_times(pa_ctx* c, const double* z, const double* v, double* out) {
  const pa_int p = NPAR;
  pa_int mark = c->used;
  if (!c->i[PA_LEAST_SQUARES]) {
    pa_symmetric_times(p, VAL(PA_OFF_LAW) + PA_C_HEAD, v, out);
    return PA_OK;
  } else {
    double* L;
    TAKE(L, p * p);
    if (pa_cholesky(p, pa_composite_R(c, z), L)) { c->used = mark; return PA_E_SINGULAR; }
    pa_cholesky_solve1(p, L, v, out);
    c->used = mark;
    return PA_OK;
  }
}

/* Columns `which` (m of them) of G = P (least squares) or Gamma: out is p x m. */
static int pa_composite_gain_columns(pa_ctx* c, const double* z, const pa_int* which, pa_int m,
                                     double* out) {
  const pa_int p = NPAR;
  pa_int mark = c->used, a, k;
  if (!c->i[PA_LEAST_SQUARES]) {
    const double* G = VAL(PA_OFF_LAW) + PA_C_HEAD;
    for (a = 0; a < p; ++a)
      for (k = 0; k < m; ++k) out[a * m + k] = G[a * p + which[k]];
    return PA_OK;
  } else {
    double* L;
    TAKE(L, p * p);
    if (pa_cholesky(p, pa_composite_R(c, z), L)) { c->used = mark; return PA_E_SINGULAR; }
    for (a = 0; a < p * m; ++a) out[a] = 0.0;
    for (k = 0; k < m; ++k) out[which[k] * m + k] = 1.0;
    pa_cholesky_solve(p, L, out, m);
    c->used = mark;
    return PA_OK;
  }
}

static int pa_composite_rates(pa_ctx* c, const pa_law_input* in, const double* theta,
                              const double* z, double* update, double* zdot) {
  const pa_int n = NV, p = NPAR, p1 = NPAR + 1, w = NV * (NPAR + 1);
  const pa_int k = pa_composite_order(c);
  const int ls = (int)c->i[PA_LEAST_SQUARES];
  const double* v = VAL(PA_OFF_LAW);
  const double kappa = v[PA_C_KAPPA], lam = v[PA_C_LAMBDA];
  const double rate_m = lam / (double)k; /* the monitor's and the restart's lambda_f / K */
  const double* Gamma = v + PA_C_HEAD;
  const double* fp = z + (k - 1) * w;                         /* W^K[Y_p] */
  const double* fp_in = k > 1 ? z + (k - 2) * w : in->Yp;     /* W^(K-1)[Y_p] */
  const double* fr = z + (2 * k - 1) * w;                     /* W^K[Y_r] */
  const double* tf = z + pa_composite_tau_f(c);              /* W^K[tau] */
  const double* R = pa_composite_R(c, z);
  const double* monitor = z + NZ - 5;
  double *Yf, *prediction, *gradient, *solved, *cov, *weight, *scratch;
  double restart, statistic, floor, fast, log_fast;
  pa_int i, j, a, b, mark = c->used;
  TAKE(Yf, w);
  TAKE(prediction, n);
  TAKE(gradient, p);
  TAKE(solved, p * (n + 1));
  TAKE(cov, n * n);
  TAKE(weight, n * (n + 1));
  for (i = 0; i < n; ++i)
    for (j = 0; j < p1; ++j)
      Yf[i * p1 + j] = lam * (fp_in[i * p1 + j] - fp[i * p1 + j]) + fr[i * p1 + j];
  for (i = 0; i < n; ++i) {
    double sum = 0.0;
    for (j = 0; j < p; ++j) sum += Yf[i * p1 + j] * theta[j];
    prediction[i] = sum + Yf[i * p1 + p] - tf[i];
  }
  for (j = 0; j < p; ++j) {
    double sum = 0.0;
    for (i = 0; i < n; ++i) sum += Yf[i * p1 + j] * prediction[i];
    gradient[j] = in->g[j] + kappa * sum;
  }
  /* solved = G [gradient, Y_f^T]: G = R^-1 (least squares) or Gamma */
  for (a = 0; a < p; ++a) {
    solved[a * (n + 1)] = gradient[a];
    for (i = 0; i < n; ++i) solved[a * (n + 1) + 1 + i] = Yf[i * p1 + a];
  }
  if (ls) {
    TAKE(scratch, p * p);
    if (pa_cholesky(p, R, scratch)) {
      memcpy(scratch, R, sizeof(double) * (size_t)(p * p));
      if (pa_lu_solve(p, scratch, solved, n + 1)) { c->used = mark; return PA_E_SINGULAR; }
    } else {
      pa_cholesky_solve(p, scratch, solved, n + 1);
    }
    for (a = 0; a < p; ++a) update[a] = -solved[a * (n + 1)];
  } else {
    TAKE(scratch, p * (n + 1));
    for (a = 0; a < p; ++a)
      for (b = 0; b <= n; ++b) {
        double sum = 0.0;
        for (j = 0; j < p; ++j) sum += Gamma[a * p + j] * solved[j * (n + 1) + b];
        scratch[a * (n + 1) + b] = sum;
      }
    memcpy(solved, scratch, sizeof(double) * (size_t)(p * (n + 1)));
    for (a = 0; a < p; ++a) update[a] = -solved[a * (n + 1)];
  }
  restart = 50.0 * rate_m * monitor[2];
  { /* stage j filters stage j - 1 (stage 0: the inputs); the restart pulls W^j[Y_p] to Y_p */
    const pa_int t0 = 2 * k * w;
    pa_int stage;
    for (stage = 0; stage < k; ++stage) {
      const double* a = z + stage * w;
      const double* a_in = stage ? a - w : in->Yp;
      const double* b = z + (k + stage) * w;
      const double* b_in = stage ? b - w : in->Yr;
      const double* t = z + t0 + stage * n;
      const double* t_in = stage ? t - n : in->tau;
      for (i = 0; i < w; ++i) {
        zdot[stage * w + i] = lam * (a_in[i] - a[i]) + restart * (in->Yp[i] - a[i]);
        zdot[(k + stage) * w + i] = lam * b_in[i] - (lam + restart) * b[i];
      }
      for (i = 0; i < n; ++i) zdot[t0 + stage * n + i] = lam * t_in[i] - (lam + restart) * t[i];
    }
  }
  if (ls) { /* R_dot = kappa Y_f^T Y_f - lambda(t) R, the sum by rows of Y_f */
    double* restrict Rdot = zdot + pa_composite_tau_f(c) + n;
    const double forgetting = monitor[4];
    for (a = 0; a < p; ++a) { /* Y_f^T Y_f: its upper triangle row by row, then mirrored */
      double* restrict out = Rdot + a * p;
      for (b = a; b < p; ++b) out[b] = 0.0;
      for (i = 0; i < n; ++i) {
        const double* restrict row = Yf + i * p1;
        const double ya = row[a];
        for (b = a; b < p; ++b) out[b] += ya * row[b];
      }
    }
    for (a = 0; a < p; ++a)
      for (b = 0; b < a; ++b) Rdot[a * p + b] = Rdot[b * p + a];
    for (a = 0; a < p * p; ++a) Rdot[a] = kappa * Rdot[a] - forgetting * R[a];
  }
  /* statistic: c eps^T (I + c Y_f G Y_f^T)^-1 eps, c = kappa / lambda_f */
  for (i = 0; i < n; ++i)
    for (j = 0; j < n; ++j) {
      double sum = 0.0;
      for (a = 0; a < p; ++a) sum += Yf[i * p1 + a] * solved[a * (n + 1) + 1 + j];
      cov[i * n + j] = sum;
    }
  {
    const double cc = kappa / lam;
    double* rhs = weight + n * n;
    for (i = 0; i < n * n; ++i) weight[i] = cc * cov[i];
    for (i = 0; i < n; ++i) weight[i * n + i] += 1.0;
    for (i = 0; i < n; ++i) rhs[i] = prediction[i];
    if (pa_lu_solve(n, weight, rhs, 1)) { c->used = mark; return PA_E_SINGULAR; }
    statistic = 0.0;
    for (i = 0; i < n; ++i) statistic += prediction[i] * rhs[i];
    statistic = cc * statistic;
  }
  floor = pa_composite_floor(c, tf);
  fast = monitor[0];
  log_fast = log((0.0 > fast ? 0.0 : fast) + floor);
  {
    double* rate = zdot + NZ - 5;
    rate[0] = rate_m * (statistic - fast);
    rate[1] = 0.2 * rate_m * (log_fast - monitor[1]);
    rate[2] = -5.0 * rate_m * monitor[2];
    rate[3] = monitor[3] > 0.0 ? -1.0 : 0.0;
    rate[4] = 0.0;
  }
  c->used = mark;
  return PA_OK;
}

/* One control period of least squares in the a-posteriori form (G. C. Goodwin and K. S. Sin,
   Adaptive Filtering, Prediction and Control, 1984, 3.3): theta_next = theta + h R_next^-1
   R_now update, the gain after the state's step (its prediction term contracts for any P);
   explicit Euler without least squares. As Composite.period_step. */
static int pa_composite_period_step(pa_ctx* c, const double* z, const double* z_next,
                                    const double* theta, const double* update, double h,
                                    double* theta_next) {
  const pa_int p = NPAR;
  pa_int mark = c->used, i;
  double *rhs, *step, *change;
  int code;
  if (!c->i[PA_LEAST_SQUARES]) {
    for (i = 0; i < p; ++i) theta_next[i] = theta[i] + h * update[i];
    return PA_OK;
  }
  TAKE(rhs, p);
  TAKE(step, p);
  TAKE(change, p * p);
  { /* R_next^-1 R_now u = u - R_next^-1 (R_next - R_now) u: a small correction */
    const double *R_now = pa_composite_R(c, z), *R_next = pa_composite_R(c, z_next);
    for (i = 0; i < p * p; ++i) change[i] = R_next[i] - R_now[i];
  }
  pa_symmetric_times(p, change, update, rhs);
  code = pa_composite_gain_times(c, z_next, rhs, step);
  if (!code)
    for (i = 0; i < p; ++i) theta_next[i] = theta[i] + h * (update[i] - step[i]);
  c->used = mark;
  return code;
}

/* lambda_0 (1 - ||P|| / k_0)^+ at R, with ||P|| = 1 / lambda_min(R). */
static int pa_composite_forgetting(pa_ctx* c, const double* R, double* out) {
  const pa_int p = NPAR;
  const double* v = VAL(PA_OFF_LAW);
  double *scratch, smallest, norm, x;
  pa_int mark = c->used;
  TAKE(scratch, p * p + 4 * p);
  smallest = pa_symmetric_min_eigenvalue(p, R, scratch);
  norm = smallest > 0.0 ? 1.0 / smallest : INFINITY;
  x = 1.0 - norm / v[PA_C_MAX_GAIN];
  *out = v[PA_C_FORGETTING] * (x > 0.0 ? x : 0.0);
  c->used = mark;
  return PA_OK;
}

/* P := P + Gamma + rho_0 I (least squares), restart the filters: in place on R, monitor. */
static int pa_composite_restart(pa_ctx* c, double* R, double* monitor, double level) {
  const pa_int p = NPAR;
  const double* v = VAL(PA_OFF_LAW);
  pa_int a, b, mark = c->used;
  if (c->i[PA_LEAST_SQUARES]) {
    const double* reset = v + PA_C_HEAD + 2 * p * p;
    double *L, *gain;
    TAKE(L, p * p);
    TAKE(gain, p * p);
    if (pa_cholesky(p, R, L)) { c->used = mark; return PA_E_SINGULAR; }
    for (a = 0; a < p * p; ++a) gain[a] = 0.0;
    for (a = 0; a < p; ++a) gain[a * p + a] = 1.0;
    pa_cholesky_solve(p, L, gain, p); /* P = R^-1 */
    for (a = 0; a < p * p; ++a) gain[a] += reset[a];
    for (a = 0; a < p; ++a)
      for (b = 0; b < a; ++b) gain[a * p + b] = gain[b * p + a] = 0.5 * (gain[a * p + b] + gain[b * p + a]);
    if (pa_cholesky(p, gain, L)) { c->used = mark; return PA_E_SINGULAR; }
    for (a = 0; a < p * p; ++a) R[a] = 0.0;
    for (a = 0; a < p; ++a) R[a * p + a] = 1.0;
    pa_cholesky_solve(p, L, R, p);
  }
  monitor[1] = level;
  monitor[2] = 1.0;
  monitor[3] = v[PA_C_HOLD];
  c->used = mark;
  return PA_OK;
}

/* After a step: R symmetric again, the change test (a change restarts), lambda(t) updated. */
static int pa_composite_constrain(pa_ctx* c, double* z) {
  const pa_int p = NPAR;
  const double* v = VAL(PA_OFF_LAW);
  double* monitor = z + NZ - 5;
  double* R = c->i[PA_LEAST_SQUARES] ? z + pa_composite_tau_f(c) + NV : 0;
  double floor, level;
  pa_int a, b;
  int code;
  if (R) {
    for (a = 0; a < p; ++a)
      for (b = 0; b <= a; ++b) R[a * p + b] = R[b * p + a] = 0.5 * (R[a * p + b] + R[b * p + a]);
  }
  floor = pa_composite_floor(c, z + pa_composite_tau_f(c));
  level = log((0.0 > monitor[0] ? 0.0 : monitor[0]) + floor);
  if (0.0 > monitor[3]) monitor[3] = 0.0;
  if (monitor[3] > 0.0) {
    monitor[1] = level;
  } else if (v[PA_C_THRESHOLD] != 0.0 && level > log(v[PA_C_THRESHOLD]) + monitor[1]) {
    code = pa_composite_restart(c, R, monitor, level); /* R is read with least squares only */
    if (code) return code;
  }
  if (R) return pa_composite_forgetting(c, R, &monitor[4]);
  return PA_OK;
}

/* W^j[Y_p](0) = Y_p(q0, qdot0), other filters 0, R(0) = Gamma^-1, the monitor at rest. */
static int pa_composite_initial_state(pa_ctx* c, const double* Yp, double forgetting0, double* z) {
  const pa_int p = NPAR, w = NV * (NPAR + 1), k = pa_composite_order(c);
  const double* v = VAL(PA_OFF_LAW);
  double* monitor = z + NZ - 5;
  pa_int i;
  for (i = 0; i < NZ; ++i) z[i] = 0.0;
  for (i = 0; i < k; ++i) memcpy(z + i * w, Yp, sizeof(double) * (size_t)w);
  if (c->i[PA_LEAST_SQUARES])
    memcpy(z + pa_composite_tau_f(c) + NV, v + PA_C_HEAD + p * p, sizeof(double) * (size_t)(p * p));
  monitor[0] = 0.0;
  monitor[1] = log(1e-300);
  monitor[2] = 0.0;
  monitor[3] = v[PA_C_HOLD];
  monitor[4] = forgetting0;
  return PA_OK;
}

static double pa_composite_lyapunov(pa_ctx* c, const double* theta, const double* truth,
                                    const double* z) {
  double* work = pa_take(c, 2 * NPAR);
  double out;
  if (!work) return NAN;
  out = pa_quadratic_term(NPAR, 1, pa_composite_R(c, z), theta, truth, work);
  c->used -= 2 * NPAR;
  return out;
}
