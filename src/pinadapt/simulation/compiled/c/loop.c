/* The closed loop of simulate(), as loop.py, continuous.py and sampled.py: `count` steps from
   step k0, either

   - continuous (mode 0): the controller (controller.c) in every RK4 stage, x = [q, qdot,
     theta_hat, z], the box, the law's constraint and its estimate restored after each step;
   - sampled (mode 1): every `every` steps the deployable controller (digital.c, the same
     code DigitalController(backend="compiled") and the C export run) on the sensors' reading
     (noise from the draws given, encoder rounding), its torque held; x = [q, qdot].

   Every step's error and torque go to the statistics; logged steps (k % log_every == 0 and
   the last) write their row to `log`. A step stops the chunk at the first torque (1), state
   (2) or sampled estimate (3) beyond the divergence limit, NaN included, as the Python loop.

   The loop's integers (li): mode, every, measuring, noise, quantised, segments, extras per
   segment, lyapunov, truth known, row size; its doubles (ld): dt, limit^2, sigma, encoder
   resolution. Truth block: the payload events' times (segments - 1), each segment's true
   parameters (p), then each segment's extras (the law's precomputed truth terms). */

enum {
  PA_L_MODE, PA_L_EVERY, PA_L_MEASURING, PA_L_NOISE, PA_L_QUANTIZED, PA_L_SEGMENTS,
  PA_L_EXTRAS, PA_L_LYAPUNOV, PA_L_TRUTH, PA_L_NROW, PA_L_COUNT
};
enum { PA_LD_DT, PA_LD_LIMIT_SQ, PA_LD_SIGMA, PA_LD_RESOLUTION, PA_LD_COUNT };

typedef struct {
  pa_ctx* c;
  const pa_int* li;
  const double* ld;
  const double* truth;
  double cached_t;
  double* cached; /* the desired point at cached_t (3 n) */
  int have_cached;
} pa_loop;

static int pa_desired_at(pa_loop* L, double t, double** out) {
  pa_ctx* c = L->c;
  if (!L->have_cached || L->cached_t != t) {
    const double* arg[8];
    double* res[8];
    const pa_int n = NV;
    int code;
    arg[0] = &t; arg[1] = VAL(PA_OFF_TRAJ);
    res[0] = L->cached; res[1] = L->cached + n; res[2] = L->cached + 2 * n;
    if ((code = pa_call(c, PA_DESIRED, arg, res))) return code;
    L->cached_t = t;
    L->have_cached = 1;
  }
  *out = L->cached;
  return PA_OK;
}

static int pa_accel(pa_ctx* c, double t, const double* q, const double* qdot, const double* tau,
                    double* out) {
  const double* arg[8];
  double* res[8];
  arg[0] = &t; arg[1] = q; arg[2] = qdot; arg[3] = tau; arg[4] = VAL(PA_OFF_PLANT);
  res[0] = out;
  return pa_call(c, PA_ACCEL, arg, res);
}

static int pa_angles(pa_ctx* c, const double* q, double* out) {
  if (c->fn[PA_ANGLES]) {
    const double* arg[8];
    double* res[8];
    arg[0] = q; res[0] = out;
    return pa_call(c, PA_ANGLES, arg, res);
  }
  memcpy(out, q, sizeof(double) * (size_t)NV);
  return PA_OK;
}

/* out = x moved by h k: configurations through the plant's integrate, the rest added. */
static int pa_move(pa_ctx* c, pa_int nx, const double* x, double h, const double* k, double* out) {
  const pa_int nq = NQ, n = NV;
  pa_int i;
  if (!c->fn[PA_INTEGRATE]) {
    for (i = 0; i < nx; ++i) out[i] = x[i] + h * k[i];
    return PA_OK;
  } else {
    const double* arg[8];
    double* res[8];
    double* dq = pa_take(c, n);
    int code;
    if (!dq) return PA_E_WORK;
    for (i = 0; i < n; ++i) dq[i] = h * k[i];
    arg[0] = x; arg[1] = dq; res[0] = out;
    code = pa_call(c, PA_INTEGRATE, arg, res);
    c->used -= n;
    if (code) return code;
    for (i = nq; i < nx; ++i) out[i] = x[i] + h * k[i - nq + n];
    return PA_OK;
  }
}

/* The segment of the truth block in force at t (the last event at or before t). */
static pa_int pa_segment(const pa_loop* L, double t) {
  pa_int j, segment = 0;
  for (j = 1; j < L->li[PA_L_SEGMENTS]; ++j)
    if (t >= L->truth[j - 1]) segment = j;
  return segment;
}

/* V = s^T M s / 2 + V_theta at a logged step (NaN where the truth is unknown or V is off). */
static int pa_lyapunov(pa_loop* L, double t, const double* q, const double* s,
                       const double* theta, const double* z, double* V) {
  pa_ctx* c = L->c;
  const pa_int p = NPAR, S = L->li[PA_L_SEGMENTS];
  pa_int segment;
  double energy;
  const double* arg[8];
  double* res[8];
  int code;
  if (!L->li[PA_L_TRUTH] || !L->li[PA_L_LYAPUNOV]) { *V = NAN; return PA_OK; }
  segment = pa_segment(L, t);
  arg[0] = &t; arg[1] = q; arg[2] = s; arg[3] = VAL(PA_OFF_PLANT);
  res[0] = &energy;
  if ((code = pa_call(c, PA_KINETIC, arg, res))) return code;
  *V = energy + pa_law_lyapunov(c, theta, L->truth + (S - 1) + segment * p,
                                L->truth + (S - 1) + S * p + segment * L->li[PA_L_EXTRAS], z);
  return PA_OK;
}

static void pa_tally(pa_ctx* c, double t, pa_int step, pa_int event_k, const double* e,
                     const double* tau, double* stats) {
  const pa_int n = NV;
  double* sq = stats + (step < event_k ? 0 : n);
  pa_int j;
  (void)t;
  for (j = 0; j < n; ++j) {
    const double a = fabs(tau[j]);
    sq[j] += e[j] * e[j];
    if (!(a <= stats[2 * n + j])) stats[2 * n + j] = a;
  }
  stats[3 * n + (step < event_k ? 0 : 1)] += 1.0;
}

static int pa_saturated(pa_ctx* c, const double* tau) {
  const double* limits = VAL(PA_OFF_LIMITS);
  pa_int j;
  if (!c->i[PA_LIMITED]) return 0;
  for (j = 0; j < NV; ++j)
    if (fabs(tau[j]) >= limits[j]) return 1;
  return 0;
}

static double pa_norm2(pa_int size, const double* v) {
  double sum = 0.0;
  pa_int j;
  for (j = 0; j < size; ++j) sum += v[j] * v[j];
  return sum;
}

/* The controller and the plant at (t, x) in one generated call (stage), then the law:
   o gets tau, e, s and the law's rates; qddot the plant's acceleration. */
static int pa_fused(pa_loop* L, double t, const double* x, pa_control_out* o, double* qddot) {
  pa_ctx* c = L->c;
  const pa_int nq = NQ, n = NV, p = NPAR;
  const double* arg[10];
  double* res[8];
  double* desired;
  int code;
  if ((code = pa_desired_at(L, t, &desired))) return code;
  arg[0] = &t; arg[1] = x; arg[2] = x + nq; arg[3] = desired; arg[4] = x + nq + n;
  arg[5] = VAL(PA_OFF_PARAM); arg[6] = VAL(PA_OFF_PLANT); arg[7] = VAL(PA_OFF_LAMBDA);
  arg[8] = VAL(PA_OFF_KD); arg[9] = VAL(PA_OFF_LIMITS);
  res[0] = o->tau; res[1] = o->e; res[2] = o->s; res[3] = o->s_law; res[4] = o->g; res[5] = qddot;
  if (c->fn[PA_STAGE](arg, res, c->fiw, c->fw, 0)) return PA_E_FUNCTION;
  if (o->Yp) {
    const double* marg[8];
    double* mres[8];
    marg[0] = x; marg[1] = x + nq; marg[2] = VAL(PA_OFF_PARAM);
    mres[0] = o->Yp; mres[1] = o->Yr;
    if ((code = pa_call(c, PA_MOMENTUM, marg, mres))) return code;
  }
  o->in.t = t;
  o->in.q = x;
  o->in.qdot = x + nq;
  o->in.s = o->s_law;
  o->in.g = o->g;
  o->in.tau = o->tau;
  o->in.Yp = o->Yp;
  o->in.Yr = o->Yr;
  return pa_law_rates_projected(c, &o->in, x + nq + n, x + nq + n + p, o->update, o->zdot);
}

/* One continuous step's stage: k = [qdot, qddot, theta_hat_dot, z_dot] at (t, x). */
static int pa_stage(pa_loop* L, double t, const double* x, pa_control_out* o, double* k) {
  pa_ctx* c = L->c;
  const pa_int nq = NQ, n = NV, p = NPAR;
  int code;
  if ((code = pa_fused(L, t, x, o, k + n))) return code;
  memcpy(k, x + nq, sizeof(double) * (size_t)n);
  memcpy(k + 2 * n, o->update, sizeof(double) * (size_t)p);
  memcpy(k + 2 * n + p, o->zdot, sizeof(double) * (size_t)NZ);
  return PA_OK;
}

/* Write the row into the log when step is logged. */
static void pa_log_row(pa_int step, pa_int last, pa_int every, pa_int nrow, const double* row,
                       double* log) {
  if (step % every == 0 || step == last)
    memcpy(log + ((step + every - 1) / every) * nrow, row, sizeof(double) * (size_t)nrow);
}

static int pa_continuous(pa_loop* L, double* x, pa_int k0, pa_int count, pa_int last,
                         pa_int every, pa_int event_k, double* log, double* row, double* stats,
                         pa_int* done) {
  pa_ctx* c = L->c;
  const pa_int nq = NQ, n = NV, p = NPAR, nz = NZ;
  const pa_int nx = NQ + NV + NPAR + NZ, nk = 2 * NV + NPAR + NZ;
  const pa_int nrow = L->li[PA_L_NROW];
  const double dt = L->ld[PA_LD_DT], limit_sq = L->ld[PA_LD_LIMIT_SQ];
  const double h2 = 0.5 * dt, h6 = dt / 6.0;
  double *k1, *k2, *k3, *k4, *xs, *sum, *desired;
  pa_control_out o;
  pa_int i, j;
  int code;
  TAKE(k1, nk); TAKE(k2, nk); TAKE(k3, nk); TAKE(k4, nk); TAKE(sum, nk); TAKE(xs, nx);
  if ((code = pa_control_buffers(c, &o))) return code;
  for (i = 0; i < count; ++i) {
    const pa_int step = k0 + i;
    const double t = (double)step * dt;
    double* q = x;
    double* qdot = x + nq;
    double* theta = x + nq + n;
    double* z = x + nq + n + p;
    *done = i;
    if ((code = pa_stage(L, t, x, &o, k1))) return code;
    memcpy(row + 4 * n + p, o.tau, sizeof(double) * (size_t)n);
    if (!(pa_norm2(n, o.tau) < limit_sq)) return 1;
    pa_tally(c, t, step, event_k, o.e, o.tau, stats);
    if (pa_saturated(c, o.tau)) stats[3 * n + 2] += 1.0;
    if (step % every == 0 || step == last) {
      if ((code = pa_desired_at(L, t, &desired))) return code;
      if ((code = pa_angles(c, q, row))) return code;
      memcpy(row + n, qdot, sizeof(double) * (size_t)n);
      memcpy(row + 2 * n, theta, sizeof(double) * (size_t)p);
      memcpy(row + 2 * n + p, desired, sizeof(double) * (size_t)n);
      memcpy(row + 3 * n + p, o.e, sizeof(double) * (size_t)n);
      if ((code = pa_lyapunov(L, t, q, o.s, theta, z, row + 5 * n + p))) return code;
      pa_log_row(step, last, every, nrow, row, log);
    }
    if (step == last) { *done = i + 1; return 0; }
    if ((code = pa_move(c, nx, x, h2, k1, xs))) return code;
    if ((code = pa_stage(L, t + h2, xs, &o, k2))) return code;
    if ((code = pa_move(c, nx, x, h2, k2, xs))) return code;
    if ((code = pa_stage(L, t + h2, xs, &o, k3))) return code;
    if ((code = pa_move(c, nx, x, dt, k3, xs))) return code;
    /* at the next step's time as the next step computes it (t + dt may differ in the last
       bit), so that the desired motion there is evaluated once for both */
    if ((code = pa_stage(L, (double)(step + 1) * dt, xs, &o, k4))) return code;
    for (j = 0; j < nk; ++j) sum[j] = k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j];
    if ((code = pa_move(c, nx, x, h6, sum, xs))) return code;
    memcpy(x, xs, sizeof(double) * (size_t)nx);
    pa_clip(c, x + nq + n);
    if (nz > 0 && (code = pa_law_constrain(c, x + nq + n + p))) return code;
    if (c->i[PA_LAW] == PA_LAW_BREGMAN) pa_bregman_estimate(c, x + nq + n + p, x + nq + n);
    if (!(pa_norm2(nq + n + p, x) < limit_sq)) { *done = i + 1; return 2; }
  }
  *done = count;
  return 0;
}

/* The sampled loop. d: the deployable controller's memory; draws: the chunk's standard
   normal draws (n per control instant); held: [tau (n), theta (p), z (nz), applied (n), has
   applied, q_measured (n), qdot_measured (n)] kept across chunks. */
static int pa_sampled(pa_loop* L, double* x, double* d, const double* draws, double* held,
                      pa_int k0, pa_int count, pa_int last, pa_int every, pa_int event_k,
                      double* log, double* row, double* stats, double* blown, pa_int* done) {
  pa_ctx* c = L->c;
  const pa_int nq = NQ, n = NV, p = NPAR, nz = NZ, nx = NQ + NV;
  const pa_int m = L->li[PA_L_EVERY], nrow = L->li[PA_L_NROW];
  const double dt = L->ld[PA_LD_DT], limit_sq = L->ld[PA_LD_LIMIT_SQ];
  const double sigma = L->ld[PA_LD_SIGMA], resolution = L->ld[PA_LD_RESOLUTION];
  const double h2 = 0.5 * dt, h6 = dt / 6.0;
  double* tau = held;
  double* theta = held + n;
  double* z = theta + p;
  double* applied = z + nz;
  double* has_applied = applied + n;
  double* q_measured = has_applied + 1;
  double* qdot_measured = q_measured + n;
  double *k1, *k2, *k3, *k4, *xs, *sum, *reading, *qm, *desired, *e, *edot, *term;
  pa_control_out o;
  pa_int i, j, sample = 0;
  int code;
  TAKE(k1, 2 * n); TAKE(k2, 2 * n); TAKE(k3, 2 * n); TAKE(k4, 2 * n); TAKE(sum, 2 * n);
  TAKE(xs, nx); TAKE(reading, n); TAKE(qm, nq); TAKE(e, n); TAKE(edot, n); TAKE(term, n);
  if ((code = pa_control_buffers(c, &o))) return code;
  for (i = 0; i < count; ++i) {
    const pa_int step = k0 + i;
    const double t = (double)step * dt;
    double* q = x;
    double* qdot = x + nq;
    *done = i;
    if ((code = pa_desired_at(L, t, &desired))) return code;
    if (step % m == 0) { /* a control instant */
      const int ideal = !L->li[PA_L_NOISE] && !L->li[PA_L_QUANTIZED];
      if ((code = pa_angles(c, q, reading))) return code;
      if (L->li[PA_L_NOISE]) {
        for (j = 0; j < n; ++j) reading[j] += 0.0 + sigma * draws[sample * n + j];
      }
      ++sample;
      if (L->li[PA_L_QUANTIZED])
        for (j = 0; j < n; ++j) reading[j] = resolution * rint(reading[j] / resolution);
      if (ideal) {
        memcpy(qm, q, sizeof(double) * (size_t)nq);
      } else if (c->fn[PA_CONFIGURATION]) {
        const double* arg[8];
        double* res[8];
        arg[0] = reading; res[0] = qm;
        if ((code = pa_call(c, PA_CONFIGURATION, arg, res))) return code;
      } else {
        memcpy(qm, reading, sizeof(double) * (size_t)nq);
      }
      memcpy(theta, d + pa_digital_at(c, PA_D_THETA), sizeof(double) * (size_t)p);
      code = pa_digital_step(c, d, t, qm, c->i[PA_FILTER_ORDER] > 0 ? 0 : qdot, tau);
      if (code) return code;
      memcpy(z, d + pa_digital_at(c, PA_D_SAMPLE_STATE), sizeof(double) * (size_t)nz);
      has_applied[0] = d[3];
      if (d[3] != 0.0) memcpy(applied, d + pa_digital_at(c, PA_D_SAMPLE_APPLIED), sizeof(double) * (size_t)n);
      memcpy(q_measured, reading, sizeof(double) * (size_t)n);
      memcpy(qdot_measured, d + pa_digital_at(c, PA_D_VELOCITY), sizeof(double) * (size_t)n);
      stats[3 * n + 3] += 1.0;
      if (L->li[PA_L_MEASURING]) {
        const double* command = d + pa_digital_at(c, PA_D_COMMAND);
        code = pa_control(c, t, q, qdot, desired, theta, z, has_applied[0] != 0.0 ? applied : 0, &o, 0);
        if (code) return code;
        for (j = 0; j < n; ++j) {
          const double diff = command[j] - o.tau[j];
          stats[3 * n + 4 + j] += diff * diff;
        }
      }
      if (pa_saturated(c, tau)) stats[3 * n + 2] += 1.0;
      {
        const double* estimate = d + pa_digital_at(c, PA_D_THETA);
        if (!(pa_norm2(p, estimate) < limit_sq)) {
          memcpy(blown, estimate, sizeof(double) * (size_t)p);
          return 3;
        }
      }
    }
    if (c->fn[PA_ERROR]) {
      const double* arg[8];
      double* res[8];
      arg[0] = q; arg[1] = desired; res[0] = e;
      if ((code = pa_call(c, PA_ERROR, arg, res))) return code;
    } else {
      for (j = 0; j < n; ++j) e[j] = q[j] - desired[j];
    }
    memcpy(row + 4 * n + p, tau, sizeof(double) * (size_t)n);
    if (!(pa_norm2(n, tau) < limit_sq)) return 1;
    pa_tally(c, t, step, event_k, e, tau, stats);
    if (step % every == 0 || step == last) {
      double* s = edot;
      if ((code = pa_angles(c, q, row))) return code;
      memcpy(row + n, qdot, sizeof(double) * (size_t)n);
      memcpy(row + 2 * n, theta, sizeof(double) * (size_t)p);
      memcpy(row + 2 * n + p, desired, sizeof(double) * (size_t)n);
      memcpy(row + 3 * n + p, e, sizeof(double) * (size_t)n);
      /* s at the true state: qdot - (qdot_d - Lambda e) */
      pa_gain_apply(n, (int)c->i[PA_LAMBDA_FULL], VAL(PA_OFF_LAMBDA), e, term);
      for (j = 0; j < n; ++j) s[j] = qdot[j] - (desired[n + j] - term[j]);
      if ((code = pa_lyapunov(L, t, q, s, theta, z, row + 5 * n + p))) return code;
      if (L->li[PA_L_MEASURING]) {
        memcpy(row + 5 * n + p + 1, q_measured, sizeof(double) * (size_t)n);
        memcpy(row + 6 * n + p + 1, qdot_measured, sizeof(double) * (size_t)n);
      }
      pa_log_row(step, last, every, nrow, row, log);
    }
    if (step == last) { *done = i + 1; return 0; }
    /* RK4 of the plant under the held torque */
    memcpy(k1, qdot, sizeof(double) * (size_t)n);
    if ((code = pa_accel(c, t, q, qdot, tau, k1 + n))) return code;
    if ((code = pa_move(c, nx, x, h2, k1, xs))) return code;
    memcpy(k2, xs + nq, sizeof(double) * (size_t)n);
    if ((code = pa_accel(c, t + h2, xs, xs + nq, tau, k2 + n))) return code;
    if ((code = pa_move(c, nx, x, h2, k2, xs))) return code;
    memcpy(k3, xs + nq, sizeof(double) * (size_t)n);
    if ((code = pa_accel(c, t + h2, xs, xs + nq, tau, k3 + n))) return code;
    if ((code = pa_move(c, nx, x, dt, k3, xs))) return code;
    memcpy(k4, xs + nq, sizeof(double) * (size_t)n);
    if ((code = pa_accel(c, t + dt, xs, xs + nq, tau, k4 + n))) return code;
    for (j = 0; j < 2 * n; ++j) sum[j] = k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j];
    if ((code = pa_move(c, nx, x, h6, sum, xs))) return code;
    memcpy(x, xs, sizeof(double) * (size_t)nx);
    if (!(pa_norm2(nx, x) < limit_sq)) { *done = i + 1; return 2; }
  }
  *done = count;
  return 0;
}

/* The loop's entry point: continuous or sampled, `count` steps from k0 (see the top). */
PA_EXPORT int pinadapt_run(pa_ctx* c, const pa_int* li, const double* ld, const double* truth,
                           double* x, double* d, const double* draws, double* held, pa_int k0,
                           pa_int count, pa_int last, pa_int every, pa_int event_k, double* log,
                           double* row, double* stats, double* blown, pa_int* done) {
  pa_loop L;
  int code;
  c->used = 0;
  L.c = c;
  L.li = li;
  L.ld = ld;
  L.truth = truth;
  L.have_cached = 0;
  L.cached_t = 0.0;
  L.cached = pa_take(c, 3 * NV);
  if (!L.cached) return PA_E_WORK;
  if (li[PA_L_MODE] == 0)
    code = pa_continuous(&L, x, k0, count, last, every, event_k, log, row, stats, done);
  else
    code = pa_sampled(&L, x, d, draws, held, k0, count, last, every, event_k, log, row, stats,
                      blown, done);
  c->used = 0;
  return code;
}
