/* The compiled controller's context: sizes and switches, the generated functions, the values.

   Python (pinadapt.control.compiled) fills a pa_ctx: the integers below (their order is
   INTS there), one pointer per generated CasADi function (NULL where the run has none), the
   runtime values P, and scratch memory sized by pa_work_size. Every array is row-major. */

typedef int (*pa_eval)(const double** arg, double** res, pa_int* iw, double* w, int mem);

/* The generated functions, by role. */
enum {
  PA_DESIRED,       /* (t, P_traj) -> (q_d, qdot_d, qddot_d) */
  PA_PRODUCTS,      /* (q, qdot, v, a, theta, g, P_param) -> (Y theta, b, Y^T g) */
  PA_MOMENTUM,      /* (q, qdot, P_param) -> ([Y_p | b_p], [Y_r | b_r]) as (p+1) x n */
  PA_ERROR,         /* (q, q_d) -> q (-) q_d (continuous joints only) */
  PA_DIFFERENCE,    /* (q0, q1) -> q1 (-) q0 (continuous joints only) */
  PA_ACCEL,         /* (t, q, qdot, tau, P_plant) -> qddot */
  PA_KINETIC,       /* (t, q, v, P_plant) -> v^T M v / 2 */
  PA_INTEGRATE,     /* (q, dq) -> q (+) dq (continuous joints only) */
  PA_ANGLES,        /* (q) -> joint coordinates (continuous joints only) */
  PA_CONFIGURATION, /* (angles) -> q (continuous joints only) */
  PA_STAGE,         /* (t, q, qdot, desired, theta, P_param, P_plant, Lambda, K_D, limits)
                       -> (tau, e, s, s_law, Y^T s_law, qddot): the continuous loop's stage
                       (Y at qddot_d with DESIRED_ACCELERATION) */
  PA_NFN
};

/* The integers, in this order. */
enum {
  PA_NQ, PA_NV, PA_NP, PA_NZ, PA_NVALUES,
  PA_LAMBDA_FULL, PA_KD_FULL, PA_BOUNDED, PA_LIMITED, PA_SAT_AWARE, PA_KNOWN,
  PA_LAW, PA_GAMMA_FULL, PA_LEAST_SQUARES, PA_NBODIES,
  PA_NMODS, PA_MOD0, PA_MOD1, PA_MOD2, PA_MOD3,
  PA_OFF_MOD0, PA_OFF_MOD1, PA_OFF_MOD2, PA_OFF_MOD3,
  PA_OFF_TRAJ, PA_OFF_PARAM, PA_OFF_PLANT, PA_OFF_LAMBDA, PA_OFF_KD, PA_OFF_LOWER,
  PA_OFF_UPPER, PA_OFF_LIMITS, PA_OFF_LAW,
  PA_FILTER_ORDER, PA_OFF_FILTER, PA_UPDATE_RK4, PA_DELAY, PA_OFF_PERIOD,
  PA_DESIRED_ACCELERATION,
  PA_NINTS
};

enum { PA_LAW_NONE, PA_LAW_GRADIENT, PA_LAW_COMPOSITE, PA_LAW_BREGMAN };
enum { PA_MOD_LEAKAGE = 1, PA_MOD_DEAD_ZONE = 2 };

/* Error codes (negative): what failed. */
enum {
  PA_OK = 0,
  PA_E_FUNCTION = -1,   /* a generated function failed */
  PA_E_WORK = -2,       /* scratch memory too small (a bug: pa_work_size is the bound) */
  PA_E_SINGULAR = -3,   /* a linear system the law solves is singular */
  PA_E_INERTIA = -4,    /* bregman: a body of the estimate is not physically consistent */
  PA_E_ARGUMENT = -5    /* a velocity missing, or given with a velocity filter */
};

typedef struct pa_ctx {
  pa_int i[PA_NINTS];
  pa_eval fn[PA_NFN];
  const double* P; /* runtime values */
  double* fw;      /* work of the generated functions (at least their largest sz_w) */
  pa_int* fiw;     /* and their integers */
  double* work;    /* the engine's scratch: pa_work_size doubles */
  pa_int work_size, used;
  double* prior;   /* the leakage's prior (p), set at the first state when not given */
} pa_ctx;

#define NQ (c->i[PA_NQ])
#define NV (c->i[PA_NV])
#define NPAR (c->i[PA_NP])
#define NZ (c->i[PA_NZ])
#define VAL(name) (c->P + c->i[name])

/* The box's faces as SlotineLi tests them (touch_lower/touch_upper): an estimate within
   1e-12 (relative) of a bound is on it, so that one rounding either side decides nothing. */
static double pa_touch_lower(double bound) {
  return isfinite(bound) ? bound + 1e-12 * (1.0 + fabs(bound)) : bound;
}
static double pa_touch_upper(double bound) {
  return isfinite(bound) ? bound - 1e-12 * (1.0 + fabs(bound)) : bound;
}

/* Scratch: a stack on c->work. */
static double* pa_take(pa_ctx* c, pa_int size) {
  double* out;
  if (c->used + size > c->work_size) return 0;
  out = c->work + c->used;
  c->used += size;
  return out;
}
#define TAKE(ptr, size) do { (ptr) = pa_take(c, (size)); if (!(ptr)) return PA_E_WORK; } while (0)

/* Call generated function `which` (arg and res hold at most 8 entries each). */
static int pa_call(pa_ctx* c, int which, const double** arg, double** res) {
  return c->fn[which](arg, res, c->fiw, c->fw, 0) ? PA_E_FUNCTION : PA_OK;
}

/* The scratch a context needs: an upper bound for every path (Python's work_size is the same
   formula). */
static pa_int pa_work_bound(pa_int nq, pa_int n, pa_int p, pa_int nz) {
  pa_int w = n * (p + 1);
  return 12 * p * p + 12 * w + 4 * nz + 24 * (nq + n + p) + 16 * n * n + 512;
}

/* What the controller hands its law (held over a control period by the RK4 update). */
typedef struct {
  double t;
  const double* q;
  const double* qdot;
  const double* s;   /* s with saturated rows zeroed (saturation-aware) */
  const double* g;   /* Y^T s */
  const double* tau; /* the torque the arm receives */
  const double* Yp;  /* composite: [Y_p | b_p], n x (p+1) */
  const double* Yr;  /* composite: [Y_r | b_r] */
} pa_law_input;
