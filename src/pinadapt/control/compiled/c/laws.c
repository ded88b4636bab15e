/* The adaptation law of a context: its base law, then its robust modifications in order
   (robust.py: sigma-leakage toward a prior, a dead zone on ||s||; Ioannou and Sun 1996,
   sections 8.4 and 8.5), and what the controller and the loops ask of it. */

/* out = G v with G the base law's gain (Gamma, P(t), or the Bregman metric's inverse). */
static int pa_law_gain_times(pa_ctx* c, const double* z, const double* v, double* out) {
  pa_int a;
  switch ((int)c->i[PA_LAW]) {
    case PA_LAW_GRADIENT: pa_gradient_gain_times(c, v, out); return PA_OK;
    case PA_LAW_COMPOSITE: return pa_composite_gain_times(c, z, v, out);
    case PA_LAW_BREGMAN: return pa_bregman_gain_times(c, z, v, out);
    default:
      for (a = 0; a < NPAR; ++a) out[a] = 0.0 * v[a];
      return PA_OK;
  }
}

/* (theta_hat_dot, z_dot) of the law with its modifications, before the box's projection. */
static int pa_law_rates(pa_ctx* c, const pa_law_input* in, const double* theta, const double* z,
                        double* update, double* zdot) {
  const pa_int p = NPAR;
  pa_int a, k;
  int code = PA_OK;
  switch ((int)c->i[PA_LAW]) {
    case PA_LAW_GRADIENT: pa_gradient_rates(c, in, update); break;
    case PA_LAW_COMPOSITE: code = pa_composite_rates(c, in, theta, z, update, zdot); break;
    case PA_LAW_BREGMAN: code = pa_bregman_rates(c, in, z, update); break; /* z_dot: follow */
    default:
      for (a = 0; a < p; ++a) update[a] = 0.0;
  }
  if (code) return code;
  for (k = 0; k < c->i[PA_NMODS]; ++k) {
    const double* v = c->P + c->i[PA_OFF_MOD0 + k];
    if (c->i[PA_MOD0 + k] == PA_MOD_LEAKAGE) {
      if (v[0] > 0.0) {
        pa_int mark = c->used;
        double *diff, *pulled;
        TAKE(diff, p);
        TAKE(pulled, p);
        for (a = 0; a < p; ++a) diff[a] = theta[a] - c->prior[a];
        code = pa_law_gain_times(c, z, diff, pulled);
        if (code) return code;
        for (a = 0; a < p; ++a) update[a] = update[a] - v[0] * pulled[a];
        c->used = mark;
      }
    } else if (c->i[PA_MOD0 + k] == PA_MOD_DEAD_ZONE) {
      double norm = 0.0;
      for (a = 0; a < NV; ++a) norm += in->s[a] * in->s[a];
      if (sqrt(norm) <= v[0])
        for (a = 0; a < p; ++a) update[a] = 0.0;
    }
  }
  return PA_OK;
}

/* The update restricted to the box's tangent cone (called when a component points out):
   zeroing, or the projection in the metric of a full gain (composite). */
static int pa_law_project(pa_ctx* c, const double* theta, const double* z, double* update) {
  const double* lower = VAL(PA_OFF_LOWER);
  const double* upper = VAL(PA_OFF_UPPER);
  pa_int a;
  if (c->i[PA_LAW] == PA_LAW_COMPOSITE) return pa_tangent_cone_projection(c, theta, z, update);
  for (a = 0; a < NPAR; ++a)
    if ((theta[a] <= pa_touch_lower(lower[a]) && update[a] < 0.0) || (theta[a] >= pa_touch_upper(upper[a]) && update[a] > 0.0))
      update[a] = 0.0;
  return PA_OK;
}

/* The law's rates as SlotineLi.law_rates: modifications, the box's projection, z following
   the final update (a law that owns its estimate). */
static int pa_law_rates_projected(pa_ctx* c, const pa_law_input* in, const double* theta,
                                  const double* z, double* update, double* zdot) {
  int code = pa_law_rates(c, in, theta, z, update, zdot);
  if (code) return code;
  if (c->i[PA_BOUNDED]) {
    const double* lower = VAL(PA_OFF_LOWER);
    const double* upper = VAL(PA_OFF_UPPER);
    int touching = 0, out = 0;
    pa_int a;
    for (a = 0; a < NPAR; ++a) {
      const int low = theta[a] <= pa_touch_lower(lower[a]), high = theta[a] >= pa_touch_upper(upper[a]);
      touching |= low | high;
      out |= (low && update[a] < 0.0) || (high && update[a] > 0.0);
    }
    if (touching && out) {
      code = pa_law_project(c, theta, z, update);
      if (code) return code;
    }
  }
  if (c->i[PA_LAW] == PA_LAW_BREGMAN) return pa_bregman_follow(c, z, update, zdot);
  return PA_OK;
}

/* After a step: the law's constraint restored (composite's R, change test, forgetting). */
static int pa_law_constrain(pa_ctx* c, double* z) {
  if (c->i[PA_LAW] == PA_LAW_COMPOSITE) return pa_composite_constrain(c, z);
  return PA_OK;
}

/* V_theta(theta_hat, theta, z); `extra`: the truth's precomputed terms (bregman). */
static double pa_law_lyapunov(pa_ctx* c, const double* theta, const double* truth,
                              const double* extra, const double* z) {
  switch ((int)c->i[PA_LAW]) {
    case PA_LAW_GRADIENT: return pa_gradient_lyapunov(c, theta, truth);
    case PA_LAW_COMPOSITE: return pa_composite_lyapunov(c, theta, truth, z);
    case PA_LAW_BREGMAN: return pa_bregman_lyapunov(c, theta, truth, extra, z);
    default: return 0.0;
  }
}
