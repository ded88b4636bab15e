/* The entry points Python calls (ctypes) on the controller's library. */

/* Sizes Python checks its mirror of pa_ctx against: sizeof(pa_ctx), PA_NINTS, PA_NFN. */
PA_EXPORT pa_int pinadapt_layout(int which) {
  switch (which) {
    case 0: return (pa_int)sizeof(pa_ctx);
    case 1: return PA_NINTS;
    case 2: return PA_NFN;
    case 3: return PA_D_END;
    default: return -1;
  }
}

/* The scratch a context of these sizes needs (doubles). */
PA_EXPORT pa_int pinadapt_work_size(pa_int nq, pa_int n, pa_int p, pa_int nz) {
  return pa_work_bound(nq, n, p, nz);
}

/* Where part `which` of the deployable controller's memory starts (PA_D_END: its size). */
PA_EXPORT pa_int pinadapt_digital_at(pa_ctx* c, int which) { return pa_digital_at(c, which); }

PA_EXPORT void pinadapt_digital_reset(pa_ctx* c, double* d, const double* theta0) {
  pa_digital_reset(c, d, theta0);
}

PA_EXPORT int pinadapt_digital_step(pa_ctx* c, double* d, double t, const double* q,
                                    const double* qdot, double* tau) {
  int code;
  c->used = 0;
  code = pa_digital_step(c, d, t, q, qdot, tau);
  c->used = 0;
  return code;
}

/* The law's initial state, for tests: theta, (q, qdot) of the first reading -> z. */
PA_EXPORT int pinadapt_initial_state(pa_ctx* c, const double* theta, const double* q,
                                     const double* qdot, double* z) {
  int code;
  c->used = 0;
  code = pa_law_initial_state(c, theta, q, qdot, z);
  c->used = 0;
  return code;
}

/* The smallest eigenvalue of a symmetric n x n matrix, for tests of linalg.c. */
PA_EXPORT double pinadapt_min_eigenvalue(pa_int n, const double* A, double* work) {
  return pa_symmetric_min_eigenvalue(n, A, work);
}

/* One controller evaluation (SlotineLi.__call__) for tests: tau, e, s, theta_hat_dot, z_dot. */
PA_EXPORT int pinadapt_control(pa_ctx* c, double t, const double* q, const double* qdot,
                               const double* desired, const double* theta, const double* z,
                               const double* applied, double* tau, double* e, double* s,
                               double* update, double* zdot) {
  pa_control_out o;
  int code;
  c->used = 0;
  if ((code = pa_control_buffers(c, &o))) return code;
  code = pa_control(c, t, q, qdot, desired, theta, z, applied, &o, 1);
  if (!code) {
    memcpy(tau, o.tau, sizeof(double) * (size_t)NV);
    memcpy(e, o.e, sizeof(double) * (size_t)NV);
    memcpy(s, o.s, sizeof(double) * (size_t)NV);
    memcpy(update, o.update, sizeof(double) * (size_t)NPAR);
    memcpy(zdot, o.zdot, sizeof(double) * (size_t)NZ);
  }
  c->used = 0;
  return code;
}
