/* The deployable controller (digital.py, DigitalController.step) and its velocity filter
   (velocity.py): one control period at a time, on measured positions.

   Its memory is one array of doubles (pa_digital_size of them), laid out by pa_digital_at:
   flags, the estimate, the law's state, the filter, the torques, and what the last step used.
   Values at PA_OFF_FILTER: b0, b1, b2, a0, a1, a2 of the filter (b with the 1/h of the
   difference quotient); at PA_OFF_PERIOD: the control period h [s]. */

enum {
  PA_D_FLAGS,        /* [has law state, has previous reading, has applied torque, has sample
                        applied torque, prior pending, steps taken, 0, 0] */
  PA_D_THETA,        /* the estimate (p) */
  PA_D_Z,            /* the law's state (nz) */
  PA_D_THETA0,       /* the initial estimate (p) */
  PA_D_PREVIOUS,     /* the filter's previous reading (nq) */
  PA_D_Z1, PA_D_Z2,  /* the filter's states (n each) */
  PA_D_APPLIED,      /* the torque applied now (n) */
  PA_D_VELOCITY,     /* the velocity the last step used (n) */
  PA_D_COMMAND,      /* the torque the last step computed (n) */
  PA_D_SAMPLE_STATE, /* the law state the last step used (nz) */
  PA_D_SAMPLE_APPLIED, /* the applied torque the last step handed its law (n) */
  PA_D_THETA_DOT,    /* the last step's theta_hat_dot (p) */
  PA_D_E, PA_D_S,    /* its e and s (n each) */
  PA_D_PRIOR,        /* the leakage's prior (p) */
  PA_D_END
};

static pa_int pa_digital_at(const pa_ctx* c, int which) {
  const pa_int n = c->i[PA_NV], p = c->i[PA_NP], nz = c->i[PA_NZ], nq = c->i[PA_NQ];
  const pa_int size[PA_D_END] = {8, p, nz, p, nq, n, n, n, n, n, nz, n, p, n, n, p};
  pa_int k, at = 0;
  for (k = 0; k < which; ++k) at += size[k];
  return at;
}

static pa_int pa_digital_size(const pa_ctx* c) { return pa_digital_at(c, PA_D_END); }

/* Back to the start: theta0 (clipped by the caller; NULL: the last one), filter at rest, no
   torque computed yet. A leakage prior still pending stays pending (the law keeps its prior). */
static void pa_digital_reset(pa_ctx* c, double* d, const double* theta0) {
  const double pending = d[4];
  pa_int k;
  for (k = 0; k < 8; ++k) d[k] = 0.0;
  d[4] = pending;
  if (theta0) memcpy(d + pa_digital_at(c, PA_D_THETA0), theta0, sizeof(double) * (size_t)NPAR);
  memcpy(d + pa_digital_at(c, PA_D_THETA), d + pa_digital_at(c, PA_D_THETA0),
         sizeof(double) * (size_t)NPAR);
}

/* The filtered differentiator: the velocity after reading q (direct form II transposed on
   the difference quotient, as VelocityFilter.__call__). */
static int pa_filter(pa_ctx* c, double* d, const double* q, double* velocity) {
  const pa_int n = NV, nq = NQ;
  const double* f = VAL(PA_OFF_FILTER);
  double* previous = d + pa_digital_at(c, PA_D_PREVIOUS);
  double* z1 = d + pa_digital_at(c, PA_D_Z1);
  double* z2 = d + pa_digital_at(c, PA_D_Z2);
  double *x;
  pa_int i, mark = c->used;
  TAKE(x, n);
  if (d[1] == 0.0) { /* the first reading: at rest */
    memcpy(previous, q, sizeof(double) * (size_t)nq);
    for (i = 0; i < n; ++i) z1[i] = z2[i] = 0.0;
    d[1] = 1.0;
  }
  if (c->fn[PA_DIFFERENCE]) {
    const double* arg[8];
    double* res[8];
    int code;
    arg[0] = previous; arg[1] = q; res[0] = x;
    if ((code = pa_call(c, PA_DIFFERENCE, arg, res))) return code;
  } else {
    for (i = 0; i < n; ++i) x[i] = q[i] - previous[i];
  }
  memcpy(previous, q, sizeof(double) * (size_t)nq);
  for (i = 0; i < n; ++i) {
    const double y = f[0] * x[i] + z1[i];
    if (c->i[PA_FILTER_ORDER] == 1) {
      z1[i] = f[1] * x[i] - f[4] * y;
    } else {
      z1[i] = f[1] * x[i] - f[4] * y + z2[i];
      z2[i] = f[2] * x[i] - f[5] * y;
    }
    velocity[i] = y;
  }
  c->used = mark;
  return PA_OK;
}

/* The law's initial state at the first reading (composite: its momentum regressor there;
   bregman: the estimate's log-Cholesky coordinates). `forgetting0`: composite's lambda at
   Gamma^-1 (from the values). */
static int pa_law_initial_state(pa_ctx* c, const double* theta, const double* q,
                                const double* qdot, double* z) {
  pa_int mark = c->used, w = NV * (NPAR + 1);
  int code = PA_OK;
  if (c->i[PA_LAW] == PA_LAW_COMPOSITE) {
    const double* arg[8];
    double* res[8];
    double *Yp, *Yr;
    TAKE(Yp, w);
    TAKE(Yr, w);
    arg[0] = q; arg[1] = qdot; arg[2] = VAL(PA_OFF_PARAM);
    res[0] = Yp; res[1] = Yr;
    if ((code = pa_call(c, PA_MOMENTUM, arg, res))) return code;
    code = pa_composite_initial_state(c, Yp, VAL(PA_OFF_LAW)[6], z);
  } else if (c->i[PA_LAW] == PA_LAW_BREGMAN) {
    code = pa_bregman_initial_state(c, theta, z);
  }
  c->used = mark;
  return code;
}

/* One control period: the torque to apply from t (tau, n). qdot: the measured velocity
   (NULL with a velocity filter). */
static int pa_digital_step(pa_ctx* c, double* d, double t, const double* q, const double* qdot,
                           double* tau) {
  const pa_int n = NV, p = NPAR, nz = NZ;
  const double h = VAL(PA_OFF_PERIOD)[0];
  double* theta = d + pa_digital_at(c, PA_D_THETA);
  double* z = d + pa_digital_at(c, PA_D_Z);
  double* applied = d + pa_digital_at(c, PA_D_APPLIED);
  double* velocity = d + pa_digital_at(c, PA_D_VELOCITY);
  double *desired, *theta_next, *z_next, *v;
  pa_control_out o;
  pa_int i, mark = c->used;
  int code;
  const int delay = (int)c->i[PA_DELAY];
  if ((c->i[PA_FILTER_ORDER] > 0) == (qdot != 0)) return PA_E_ARGUMENT;
  TAKE(desired, 3 * n);
  TAKE(theta_next, p);
  TAKE(z_next, nz > 0 ? nz : 1);
  TAKE(v, n);
  if ((code = pa_control_buffers(c, &o))) return code;
  if (qdot) {
    memcpy(v, qdot, sizeof(double) * (size_t)n);
  } else if ((code = pa_filter(c, d, q, v))) {
    return code;
  }
  if (d[0] == 0.0) { /* the law's state from the first reading */
    if (d[4] != 0.0 && c->prior) {
      memcpy(c->prior, theta, sizeof(double) * (size_t)p); /* the leakage's prior: theta(0) */
      d[4] = 0.0;
    }
    if ((code = pa_law_initial_state(c, theta, q, v, z))) return code;
    d[0] = 1.0;
  }
  if (delay && d[2] == 0.0) {
    for (i = 0; i < n; ++i) applied[i] = 0.0;
    d[2] = 1.0;
  }
  {
    const double* arg[8];
    double* res[8];
    arg[0] = &t; arg[1] = VAL(PA_OFF_TRAJ);
    res[0] = desired; res[1] = desired + n; res[2] = desired + 2 * n;
    if ((code = pa_call(c, PA_DESIRED, arg, res))) return code;
  }
  code = pa_control(c, t, q, v, desired, theta, z, delay ? applied : 0, &o, 1);
  if (code) return code;
  memcpy(d + pa_digital_at(c, PA_D_SAMPLE_STATE), z, sizeof(double) * (size_t)nz);
  d[3] = delay ? 1.0 : 0.0;
  if (delay) memcpy(d + pa_digital_at(c, PA_D_SAMPLE_APPLIED), applied, sizeof(double) * (size_t)n);
  if (!c->i[PA_UPDATE_RK4]) {
    for (i = 0; i < nz; ++i) z_next[i] = z[i] + h * o.zdot[i];
    if (c->i[PA_LAW] == PA_LAW_COMPOSITE) {
      code = pa_composite_period_step(c, z, z_next, theta, o.update, h, theta_next);
      if (code) return code;
    } else {
      for (i = 0; i < p; ++i) theta_next[i] = theta[i] + h * o.update[i];
    }
  } else {
    double *k2, *k3, *k4, *zk2, *zk3, *zk4, *th, *zz;
    const double h2 = 0.5 * h;
    TAKE(k2, p); TAKE(k3, p); TAKE(k4, p); TAKE(th, p);
    TAKE(zk2, nz > 0 ? nz : 1); TAKE(zk3, nz > 0 ? nz : 1); TAKE(zk4, nz > 0 ? nz : 1);
    TAKE(zz, nz > 0 ? nz : 1);
    for (i = 0; i < p; ++i) th[i] = theta[i] + h2 * o.update[i];
    for (i = 0; i < nz; ++i) zz[i] = z[i] + h2 * o.zdot[i];
    if ((code = pa_law_rates_projected(c, &o.in, th, zz, k2, zk2))) return code;
    for (i = 0; i < p; ++i) th[i] = theta[i] + h2 * k2[i];
    for (i = 0; i < nz; ++i) zz[i] = z[i] + h2 * zk2[i];
    if ((code = pa_law_rates_projected(c, &o.in, th, zz, k3, zk3))) return code;
    for (i = 0; i < p; ++i) th[i] = theta[i] + h * k3[i];
    for (i = 0; i < nz; ++i) zz[i] = z[i] + h * zk3[i];
    if ((code = pa_law_rates_projected(c, &o.in, th, zz, k4, zk4))) return code;
    for (i = 0; i < p; ++i)
      theta_next[i] = theta[i] + h / 6.0 * (o.update[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    for (i = 0; i < nz; ++i)
      z_next[i] = z[i] + h / 6.0 * (o.zdot[i] + 2.0 * zk2[i] + 2.0 * zk3[i] + zk4[i]);
  }
  pa_clip(c, theta_next);
  if (nz > 0 && (code = pa_law_constrain(c, z_next))) return code;
  memcpy(theta, theta_next, sizeof(double) * (size_t)p);
  memcpy(z, z_next, sizeof(double) * (size_t)nz);
  memcpy(velocity, v, sizeof(double) * (size_t)n);
  memcpy(d + pa_digital_at(c, PA_D_COMMAND), o.tau, sizeof(double) * (size_t)n);
  memcpy(d + pa_digital_at(c, PA_D_THETA_DOT), o.update, sizeof(double) * (size_t)p);
  memcpy(d + pa_digital_at(c, PA_D_E), o.e, sizeof(double) * (size_t)n);
  memcpy(d + pa_digital_at(c, PA_D_S), o.s, sizeof(double) * (size_t)n);
  if (delay) {
    memcpy(tau, applied, sizeof(double) * (size_t)n);
    memcpy(applied, o.tau, sizeof(double) * (size_t)n);
  } else {
    memcpy(tau, o.tau, sizeof(double) * (size_t)n);
    memcpy(applied, o.tau, sizeof(double) * (size_t)n);
  }
  d[5] += 1.0;
  c->used = mark;
  return PA_OK;
}
