/* The update projected onto the box's tangent cone in the metric G^-1 of the law's gain G
   (projection.py): the multipliers of the components at a bound solve a bound-constrained
   quadratic program by the active-set method of Lawson and Hanson (Solving Least Squares
   Problems, 1974, ch. 23), step for step as the Python. */

/* mu = argmin mu^T H mu / 2 + lin^T mu, mu_i >= 0 unless free_i (H: m x m). */
static int pa_bounded_quadratic(pa_ctx* c, pa_int m, const double* H, const double* lin,
                                const int* free_, double* mu) {
  pa_int i, j, k, inner, iteration, mark = c->used;
  double *A, *rhs, *trial, *gradient, tolerance, largest = 0.0;
  int *passive, *index;
  if (m == 1) {
    double value = -lin[0] / H[0];
    mu[0] = free_[0] ? value : (value < 0.0 ? 0.0 : value); /* np.maximum: NaN stays */
    return PA_OK;
  }
  TAKE(A, m * m);
  TAKE(rhs, m);
  TAKE(trial, m);
  TAKE(gradient, m);
  {
    double* raw;
    TAKE(raw, 2 * m); /* the passive flags and an index list, as doubles' room */
    passive = (int*)raw;
    index = passive + m;
  }
  for (i = 0; i < m; ++i) { mu[i] = 0.0; passive[i] = free_[i]; }
#define PA_SOLVE_PASSIVE(out)                                                    \
  do {                                                                           \
    pa_int np_ = 0, a_, b_;                                                      \
    for (a_ = 0; a_ < m; ++a_) if (passive[a_]) index[np_++] = (int)a_;          \
    for (a_ = 0; a_ < np_; ++a_) {                                               \
      for (b_ = 0; b_ < np_; ++b_) A[a_ * np_ + b_] = H[index[a_] * m + index[b_]]; \
      rhs[a_] = -lin[index[a_]];                                                 \
    }                                                                            \
    for (a_ = 0; a_ < m; ++a_) (out)[a_] = 0.0;                                  \
    if (np_ > 0) {                                                               \
      if (pa_lu_solve(np_, A, rhs, 1)) { c->used = mark; return PA_E_SINGULAR; } \
      for (a_ = 0; a_ < np_; ++a_) (out)[index[a_]] = rhs[a_];                   \
    }                                                                            \
  } while (0)
  {
    int any = 0;
    for (i = 0; i < m; ++i) any |= passive[i];
    if (any) PA_SOLVE_PASSIVE(mu);
  }
  for (i = 0; i < m; ++i) if (fabs(lin[i]) > largest) largest = fabs(lin[i]);
  tolerance = 1e-13 * (largest + 1e-300);
  for (iteration = 0; iteration < 3 * m + 3; ++iteration) {
    pa_int entering = -1;
    for (i = 0; i < m; ++i) {
      double sum = 0.0;
      for (j = 0; j < m; ++j) sum += H[i * m + j] * mu[j];
      gradient[i] = sum + lin[i];
    }
    for (i = 0; i < m; ++i)
      if (!passive[i] && gradient[i] < -tolerance && (entering < 0 || gradient[i] < gradient[entering]))
        entering = i;
    if (entering < 0) break;
    passive[entering] = 1;
    for (inner = 0; inner <= m; ++inner) {
      int negative = 0;
      double ratio = INFINITY;
      PA_SOLVE_PASSIVE(trial);
      if (inner == 0 && trial[entering] <= 0.0) { c->used = mark; return PA_OK; }
      pa_int blocking = -1;
      for (k = 0; k < m; ++k)
        if (passive[k] && !free_[k] && trial[k] <= 0.0) {
          double r = mu[k] / (mu[k] - trial[k]);
          negative = 1;
          if (blocking < 0 || (ratio == ratio && (r < ratio || r != r))) { /* np.argmin: */
            ratio = r;  /* the first minimum, or the first NaN */
            blocking = k;
          }
        }
      if (!negative) {
        for (k = 0; k < m; ++k) mu[k] = trial[k];
        break;
      }
      for (k = 0; k < m; ++k) mu[k] = mu[k] + ratio * (trial[k] - mu[k]);
      mu[blocking] = 0.0; /* the blocking one exactly (not round-off) */
      for (k = 0; k < m; ++k) {
        passive[k] = passive[k] && (free_[k] || mu[k] > 0.0);
        if (!passive[k]) mu[k] = 0.0;
      }
    }
  }
#undef PA_SOLVE_PASSIVE
  c->used = mark;
  return PA_OK;
}

static int pa_tangent_cone_projection(pa_ctx* c, const double* theta, const double* z,
                                      double* update) {
  const pa_int p = NPAR;
  const double* lower = VAL(PA_OFF_LOWER);
  const double* upper = VAL(PA_OFF_UPPER);
  pa_int a, i, j, m = 0, mark = c->used;
  double *columns, *H, *lin, *mu, *sign, *out;
  pa_int* touching;
  int* held;
  int code;
  {
    double* raw;
    TAKE(raw, 2 * p);
    touching = (pa_int*)raw;
    held = (int*)(raw + p);
  }
  for (a = 0; a < p; ++a) {
    const int low = theta[a] <= pa_touch_lower(lower[a]), high = theta[a] >= pa_touch_upper(upper[a]);
    if (low || high) {
      held[m] = low && high;
      touching[m++] = a;
    }
  }
  TAKE(columns, p * m);
  TAKE(H, m * m);
  TAKE(lin, m);
  TAKE(mu, m);
  TAKE(sign, m);
  TAKE(out, p);
  for (i = 0; i < m; ++i) sign[i] = theta[touching[i]] <= pa_touch_lower(lower[touching[i]]) ? 1.0 : -1.0;
  code = pa_composite_gain_columns(c, z, touching, m, columns);
  if (code) { c->used = mark; return code; }
  for (a = 0; a < p; ++a)
    for (i = 0; i < m; ++i) columns[a * m + i] *= sign[i]; /* P_{:,S} D */
  for (i = 0; i < m; ++i) {
    for (j = 0; j < m; ++j) H[i * m + j] = columns[touching[i] * m + j] * sign[i]; /* D P_SS D */
    lin[i] = sign[i] * update[touching[i]];
  }
  code = pa_bounded_quadratic(c, m, H, lin, held, mu);
  if (code) { c->used = mark; return code; }
  for (a = 0; a < p; ++a) {
    double sum = 0.0;
    for (i = 0; i < m; ++i) sum += columns[a * m + i] * mu[i];
    out[a] = update[a] + sum;
  }
  for (i = 0; i < m; ++i) {
    const double inside = sign[i] * out[touching[i]];
    if (mu[i] != 0.0 || inside < 0.0) out[touching[i]] = 0.0;
  }
  memcpy(update, out, sizeof(double) * (size_t)p);
  c->used = mark;
  return PA_OK;
}
