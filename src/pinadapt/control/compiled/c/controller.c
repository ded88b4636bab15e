/* The Slotine-Li controller (controller.py, SlotineLi.__call__), step for step:

     e = q (-) q_d, qdot_r = qdot_d - Lambda e, qddot_r = qddot_d - Lambda edot, s = qdot - qdot_r,
     tau = sat(Y theta - K_D s + b), theta_hat_dot = Proj(f(Y^T s_law, theta, z)) (the law's
     Y at qddot_d instead of qddot_r with DESIRED_ACCELERATION),

   with the regressor products Y theta, b and Y^T g from the parameterisation's generated
   function, the law of laws.c and the box's projection. Values: Lambda and K_D (diagonals
   when diagonal), the box, the torque limits. */

typedef struct {
  double* tau;     /* torque (saturated) */
  double* e;       /* q (-) q_d */
  double* s;       /* qdot - qdot_r */
  double* update;  /* projected theta_hat_dot */
  double* zdot;    /* the law's state rate */
  double* qdot_r;
  double* qddot_r;
  double* s_law;   /* held law inputs */
  double* g;
  double* tau_law;
  double* Yp;
  double* Yr;
  pa_law_input in;
} pa_control_out;

/* Buffers for one controller evaluation, from the scratch stack. */
static int pa_control_buffers(pa_ctx* c, pa_control_out* o) {
  const pa_int n = NV, p = NPAR, w = NV * (NPAR + 1);
  TAKE(o->tau, n);
  TAKE(o->e, n);
  TAKE(o->s, n);
  TAKE(o->update, p);
  TAKE(o->zdot, NZ > 0 ? NZ : 1);
  TAKE(o->qdot_r, n);
  TAKE(o->qddot_r, n);
  TAKE(o->s_law, n);
  TAKE(o->g, p);
  TAKE(o->tau_law, n);
  if (c->i[PA_LAW] == PA_LAW_COMPOSITE) {
    TAKE(o->Yp, w);
    TAKE(o->Yr, w);
  } else {
    o->Yp = o->Yr = 0;
  }
  return PA_OK;
}

/* v = A x for a symmetric gain stored as a diagonal (full = 0) or an n x n matrix. */
static void pa_gain_apply(pa_int n, int full, const double* A, const double* x, double* out) {
  pa_int i;
  if (full) {
    pa_symmetric_times(n, A, x, out);
    return;
  }
  for (i = 0; i < n; ++i) out[i] = A[i] * x[i];
}

static int pa_products(pa_ctx* c, const double* q, const double* qdot, const double* v,
                       const double* a, const double* theta, const double* g, double* Ytheta,
                       double* known, double* Yg) {
  const double* arg[8];
  double* res[8];
  arg[0] = q; arg[1] = qdot; arg[2] = v; arg[3] = a; arg[4] = theta; arg[5] = g;
  arg[6] = VAL(PA_OFF_PARAM);
  res[0] = Ytheta; res[1] = known; res[2] = Yg;
  return pa_call(c, PA_PRODUCTS, arg, res);
}

/* The controller at (q, qdot) with estimate theta and law state z; `applied`: the torque the
   arm receives when it is not this command (a delay), else NULL. With rates = 0 only the
   torque, e and s are computed (the loop's torque at the true state). */
static int pa_control(pa_ctx* c, double t, const double* q, const double* qdot,
                      const double* desired, const double* theta, const double* z,
                      const double* applied, pa_control_out* o, int rates) {
  const pa_int n = NV;
  const double* q_d = desired;
  const double* qdot_d = desired + n;
  const double* qddot_d = desired + 2 * n;
  const double* lambda = VAL(PA_OFF_LAMBDA);
  const double* limits = VAL(PA_OFF_LIMITS);
  double *edot, *term, *known;
  pa_int i, mark = c->used;
  int code;
  TAKE(edot, n);
  TAKE(term, n);
  TAKE(known, n);
  if (c->fn[PA_ERROR]) {
    const double* arg[8];
    double* res[8];
    arg[0] = q; arg[1] = q_d; res[0] = o->e;
    if ((code = pa_call(c, PA_ERROR, arg, res))) return code;
  } else {
    for (i = 0; i < n; ++i) o->e[i] = q[i] - q_d[i];
  }
  for (i = 0; i < n; ++i) edot[i] = qdot[i] - qdot_d[i];
  pa_gain_apply(n, (int)c->i[PA_LAMBDA_FULL], lambda, o->e, term);
  for (i = 0; i < n; ++i) o->qdot_r[i] = qdot_d[i] - term[i];
  pa_gain_apply(n, (int)c->i[PA_LAMBDA_FULL], lambda, edot, term);
  for (i = 0; i < n; ++i) o->qddot_r[i] = qddot_d[i] - term[i];
  for (i = 0; i < n; ++i) o->s[i] = qdot[i] - o->qdot_r[i];
  code = pa_products(c, q, qdot, o->qdot_r, o->qddot_r, theta, o->s, o->tau, known, o->g);
  if (code) return code;
  pa_gain_apply(n, (int)c->i[PA_KD_FULL], VAL(PA_OFF_KD), o->s, term);
  for (i = 0; i < n; ++i) o->tau[i] = o->tau[i] - term[i];
  if (c->i[PA_KNOWN])
    for (i = 0; i < n; ++i) o->tau[i] = o->tau[i] + known[i];
  if (c->i[PA_LIMITED])
    for (i = 0; i < n; ++i) {
      double x = o->tau[i];
      if (x < -limits[i]) x = -limits[i];
      if (x > limits[i]) x = limits[i];
      o->tau[i] = x;
    }
  for (i = 0; i < n; ++i) {
    o->s_law[i] = o->s[i];
    o->tau_law[i] = applied ? applied[i] : o->tau[i];
  }
  { /* Y^T s_law again where it is not the torque's Y^T s: a saturated joint's row of s zeroed,
       or the law's regressor at qddot_d (needed for the rates only) */
    const int desired = rates && c->i[PA_DESIRED_ACCELERATION];
    int again = desired;
    if (c->i[PA_SAT_AWARE])
      for (i = 0; i < n; ++i)
        if (fabs(o->tau_law[i]) >= limits[i]) { o->s_law[i] = 0.0; again = 1; }
    if (again) {
      const double* a = desired ? qddot_d : o->qddot_r;
      code = pa_products(c, q, qdot, o->qdot_r, a, theta, o->s_law, term, known, o->g);
      if (code) return code;
    }
  }
  c->used = mark;
  if (!rates) return PA_OK;
  if (o->Yp) {
    const double* arg[8];
    double* res[8];
    arg[0] = q; arg[1] = qdot; arg[2] = VAL(PA_OFF_PARAM);
    res[0] = o->Yp; res[1] = o->Yr;
    if ((code = pa_call(c, PA_MOMENTUM, arg, res))) return code;
  }
  o->in.t = t;
  o->in.q = q;
  o->in.qdot = qdot;
  o->in.s = o->s_law;
  o->in.g = o->g;
  o->in.tau = o->tau_law;
  o->in.Yp = o->Yp;
  o->in.Yr = o->Yr;
  return pa_law_rates_projected(c, &o->in, theta, z, o->update, o->zdot);
}

/* theta clipped to the box after a step (np.maximum then np.minimum: NaN stays). */
static void pa_clip(pa_ctx* c, double* theta) {
  const double* lower = VAL(PA_OFF_LOWER);
  const double* upper = VAL(PA_OFF_UPPER);
  pa_int a;
  if (!c->i[PA_BOUNDED]) return;
  for (a = 0; a < NPAR; ++a) {
    if (theta[a] < lower[a]) theta[a] = lower[a];
    if (theta[a] > upper[a]) theta[a] = upper[a];
  }
}
