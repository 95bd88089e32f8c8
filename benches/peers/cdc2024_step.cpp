// The cdc2024 case study's closed loop, hand-written in C++: the peer of sbfc's
// `cargo bench -p sbfc --bench closed_loop` ("cdc2024 30 s run": SBFC, faults, limits,
// disturbance, RK4 at 10 kHz for 30 s, RMS cost observer over [0, 10) s).
//
// The same operations in the same order as sbfc (crates/sbfc/src/sim/mod.rs, sim/rk4.rs,
// dynamics/two_link.rs, control/sbfc.rs, actuator/*.rs, disturbance.rs, reference.rs,
// sim/metrics.rs), except that the sines and cosines are std::sin / std::cos (glibc) where sbfc
// uses its own trigonometric caches: results agree to rounding, not to the bit
// (benches/peers/README.md).
//
// Usage: cdc2024_step [--repeat R] [--batch B] [--duration T] [--window A B]
//                     [--gains d1 d2 z1 z2 s1 s2 k1 k2]
// Prints one JSON object: the cost, the final state and φ̂, and ns per step (best and median of
// R timed units of B runs each: on a loaded machine the best of many short units would flatter
// a short run against benchmarks timed in longer samples, so B makes a unit tens of ms long).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

const double PI = 3.14159265358979323846;

// SBFC gains (control/sbfc.rs, SbfcGains::CDC2024 by default).
struct Gains
{
  double delta1 = 62.0, delta2 = 75.0, zeta1 = 0.2, zeta2 = 3.5;
  double sigma1 = 5.6, sigma2 = 1.9, k1 = 1.4, k2 = 0.96;
};

// The products of the two-link arm's constants (dynamics/two_link.rs, Coefficients), each
// rounded as sbfc rounds them.
struct Arm
{
  double m1_lc1_sq, m2, l1_sq_lc2_sq, two_l1_lc2, i1, i2, m22, m2_l1_lc2, neg_m2_l1_lc2, g1, g2;

  // TwoLink::cdc2024: l = (1.0, 0.8) m, 1 kg point masses at the link ends, g = 9.81.
  Arm()
  {
    const double m[2] = {1.0, 1.0}, l[2] = {1.0, 0.8}, lc[2] = {1.0, 0.8}, in[2] = {0.0, 0.0};
    const double g = 9.81;
    m1_lc1_sq = m[0] * lc[0] * lc[0];
    m2 = m[1];
    l1_sq_lc2_sq = l[0] * l[0] + lc[1] * lc[1];
    two_l1_lc2 = 2.0 * l[0] * lc[1];
    i1 = in[0];
    i2 = in[1];
    m22 = m[1] * lc[1] * lc[1] + in[1];
    m2_l1_lc2 = m[1] * l[0] * lc[1];
    neg_m2_l1_lc2 = -m[1] * l[0] * lc[1];
    g1 = (m[0] * lc[0] + m[1] * l[0]) * g;
    g2 = m[1] * lc[1] * g;
  }

  void mass(double c2, double & m11, double & m12) const
  {
    m12 = m22 + m2_l1_lc2 * c2;
    m11 = m1_lc1_sq + m2 * (l1_sq_lc2_sq + two_l1_lc2 * c2) + i1 + i2;
  }

  // I_min⁻¹ = max over q of λmax(M(q)), at cos q2 = ±1 (TwoLink::inverse_inertia_bound).
  double inverse_inertia_bound() const
  {
    auto lmax = [&](double c2) {
      double a, b;
      mass(c2, a, b);
      const double d = m22;
      return 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + b * b);
    };
    return std::max(lmax(1.0), lmax(-1.0));
  }

  // q̈ = M⁻¹ (τ − C q̇ − G).
  inline void forward_dynamics(const double * q, const double * qd, const double * tau,
                               double * qdd) const
  {
    const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
    const double s2 = std::sin(q[1]), c2 = std::cos(q[1]);
    const double c12 = c1 * c2 - s1 * s2;
    double m11, m12;
    mass(c2, m11, m12);
    const double h = neg_m2_l1_lc2 * s2;
    const double gg2 = g2 * c12;
    const double gg1 = g1 * c1 + gg2;
    const double b1 = h * qd[1] * (2.0 * qd[0] + qd[1]) + gg1;
    const double b2 = -h * qd[0] * qd[0] + gg2;
    const double r1 = tau[0] - b1, r2 = tau[1] - b2;
    const double inv_det = 1.0 / (m11 * m22 - m12 * m12);
    qdd[0] = (m22 * r1 - m12 * r2) * inv_det;
    qdd[1] = (m11 * r2 - m12 * r1) * inv_det;
  }
};

// One permanent fault (actuator/fault.rs): ε = ε_max (1 − e^{−γ (t − start)}) from its onset.
struct Fault
{
  double start, epsilon_max, gamma, t_sat;

  inline void at(double t, double & eps, double & ts) const
  {
    if (t >= start)
    {
      const double x = gamma * (t - start);
      const double rise = x > 40.0 ? 1.0 : -std::expm1(-x);
      eps = 0.0 + (epsilon_max - 0.0) * rise;
      ts = t_sat;
    }
    else
    {
      eps = 0.0;
      ts = 0.0;
    }
  }
};

// What the actuators did at a sample (actuator/mod.rs, ActuatorOutput): observers may read it.
struct ActuatorOutput
{
  double epsilon[2], t[2], s[2], lambda_bar[2], s_max[2];
  bool saturated[2];
};

// Running cost of one window (sim/metrics.rs, CostAccumulator), RMS of ē.
struct Cost
{
  long ka, kb, count = 0;
  double mean = 0.0, m2 = 0.0, sum_sq = 0.0;

  inline void observe(long k, const double * e1, const double * e2)
  {
    if (k >= ka && k < kb)
    {
      const double e_bar = std::sqrt(0.0 + e1[0] * e1[0] + e1[1] * e1[1] + e2[0] * e2[0] +
                                     e2[1] * e2[1]);
      count += 1;
      const double delta = e_bar - mean;
      mean += delta / double(count);
      m2 += delta * (e_bar - mean);
      sum_sq += e_bar * e_bar;
    }
  }

  double cost() const { return count == 0 ? INFINITY : std::sqrt(sum_sq / double(count)); }
};

struct Result
{
  double cost, q[2], qd[2], phi_hat[2];
  long steps;
  bool diverged;
};

struct Loop
{
  Arm arm;
  Gains g;
  double i_min_inv;
  Fault faults[2] = {{10.0, 0.85, 0.5, 15.0}, {15.0, 0.85, 50.0, -10.0}}; // case_study::faults
  double lower = -80.0, upper = 80.0;                                     // TorqueLimit::CDC2024
  double omega = PI / 4.0, phase[2] = {0.0, PI / 3.0}, offset[2] = {-1.0, 0.0}, amp = 1.0;
  double dt = 1e-4;
  ActuatorOutput act;

  explicit Loop(const Gains & gains) : g(gains), i_min_inv(arm.inverse_inertia_bound()) {}

  // Eq. 3007 at torque level: d = [0.6 sin(0.8 q̇1 q2) + 3 sin(2t), −1.6 sin(1.8 q2) +
  // 1.3 sin(0.7 q̇2) − 0.2 q2]; τ = S(T) + d; then the forward dynamics.
  inline void acceleration(double t, const double * s, const double * q, const double * qd,
                           double * qdd) const
  {
    const double d0 = 0.6 * std::sin(0.8 * qd[0] * q[1]) + 3.0 * std::sin(2.0 * t);
    const double d1 = -1.6 * std::sin(1.8 * q[1]) + 1.3 * std::sin(0.7 * qd[1]) - 0.2 * q[1];
    const double tau[2] = {s[0] + d0, s[1] + d1};
    arm.forward_dynamics(q, qd, tau, qdd);
  }

  // Classic RK4 with S(T) held (sim/rk4.rs).
  inline void rk4(double t, double h, const double * s, double * q, double * qd) const
  {
    double sq[2] = {q[0], q[1]}, sqd[2] = {qd[0], qd[1]}, sqdd[2];
    acceleration(t, s, sq, sqd, sqdd);
    double v_sum[2] = {sqd[0], sqd[1]}, a_sum[2] = {sqdd[0], sqdd[1]};
    const double cs[3] = {0.5, 0.5, 1.0}, ws[3] = {2.0, 2.0, 1.0};
    for (int j = 0; j < 3; ++j)
    {
      const double ch = cs[j] * h;
      for (int i = 0; i < 2; ++i)
      {
        const double v = sqd[i], a = sqdd[i];
        sq[i] = q[i] + ch * v;
        sqd[i] = qd[i] + ch * a;
      }
      acceleration(t + ch, s, sq, sqd, sqdd);
      for (int i = 0; i < 2; ++i)
      {
        v_sum[i] += ws[j] * sqd[i];
        a_sum[i] += ws[j] * sqdd[i];
      }
    }
    for (int i = 0; i < 2; ++i)
    {
      q[i] += h / 6.0 * v_sum[i];
      qd[i] += h / 6.0 * a_sum[i];
    }
  }

  Result run(long steps, long ka, long kb)
  {
    double q[2] = {0.0, 0.0}, qd[2] = {0.0, 0.0}, tc[2] = {0.0, 0.0};
    double phi[2] = {0.1, 0.1};
    const double ts = 1.0 * dt; // control period, control_every = 1
    Cost cost{ka, kb};
    bool diverged = false;
    long k = 0;
    while (k < steps)
    {
      const double t = double(k) * dt;
      // 1. Reference (eq. 30007), errors (eq. 14), SBFC (eq. 15, 21–24, 212).
      double q_d[2], qd_d[2], qdd_d[2], e1[2], e2[2];
      for (int i = 0; i < 2; ++i)
      {
        const double a = omega * t + phase[i];
        const double sn = std::sin(a), cs = std::cos(a);
        q_d[i] = offset[i] + amp * sn;
        qd_d[i] = amp * omega * cs;
        qdd_d[i] = -amp * omega * omega * sn;
        e1[i] = q[i] - q_d[i];
        e2[i] = qd[i] - qd_d[i];
      }
      (void)qdd_d;
      const double half_gain1 = 0.5 * (g.delta1 + g.zeta1 * phi[0]);
      const double half_gain2 = 0.5 * (g.delta2 + g.zeta2 * phi[1]) * i_min_inv;
      double q1_sq = 0.0, q2_sq = 0.0;
      for (int i = 0; i < 2; ++i)
      {
        const double q1 = q[i] - q_d[i];
        const double kappa1 = -half_gain1 * q1;
        const double q2 = (qd[i] - qd_d[i]) - kappa1;
        q1_sq += q1 * q1;
        q2_sq += q2 * q2;
        tc[i] = -half_gain2 * q2;
      }
      const double decay[2] = {g.k1 * g.sigma1, g.k2 * g.sigma2};
      const double drive[2] = {0.5 * g.zeta1 * g.k1 * q1_sq, 0.5 * g.zeta2 * g.k2 * q2_sq};
      for (int i = 0; i < 2; ++i)
        phi[i] = phi[i] + ts * (drive[i] - decay[i] * phi[i]);

      // 2. Faults (eq. 3–4) and the limit S(T) (eq. 6–9, 11); the cost observer.
      for (int i = 0; i < 2; ++i)
      {
        double eps, t_sat;
        faults[i].at(t, eps, t_sat);
        const double torque = tc[i] + eps * (t_sat - tc[i]);
        double s1 = 1.0, s2 = 0.0, applied = torque;
        if (torque >= upper || torque <= lower)
        {
          const double bound = torque >= upper ? upper : lower;
          s1 = 1.0 / (std::fabs(torque) + 1.0);
          s2 = bound - torque * s1;
          applied = bound;
        }
        act.epsilon[i] = eps;
        act.t[i] = torque;
        act.s[i] = applied;
        act.lambda_bar[i] = s1 * (1.0 - eps);
        act.s_max[i] = s2 + s1 * eps * t_sat;
        act.saturated[i] = applied != torque;
      }
      cost.observe(k, e1, e2);

      // 3. RK4 with S(T) held; divergence bounds 1e4.
      rk4(t, dt, act.s, q, qd);
      k += 1;
      bool inside = true;
      for (int i = 0; i < 2; ++i)
        inside = inside && std::fabs(q[i]) <= 1e4 && std::fabs(qd[i]) <= 1e4;
      if (!inside)
      {
        diverged = true;
        break;
      }
    }
    return Result{cost.cost(), {q[0], q[1]}, {qd[0], qd[1]}, {phi[0], phi[1]}, k, diverged};
  }
};

} // namespace

int main(int argc, char ** argv)
{
  Gains g;
  int repeat = 10, batch = 1;
  double duration = 30.0, wa = 0.0, wb = 10.0;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc)
      repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--batch") && i + 1 < argc)
      batch = std::max(std::atoi(argv[++i]), 1);
    else if (!std::strcmp(argv[i], "--duration") && i + 1 < argc)
      duration = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--window") && i + 2 < argc)
    {
      wa = std::atof(argv[++i]);
      wb = std::atof(argv[++i]);
    }
    else if (!std::strcmp(argv[i], "--gains") && i + 8 < argc)
    {
      double * x[8] = {&g.delta1, &g.delta2, &g.zeta1, &g.zeta2,
                       &g.sigma1, &g.sigma2, &g.k1,     &g.k2};
      for (auto * p : x)
        *p = std::atof(argv[++i]);
    }
    else
    {
      std::fprintf(stderr, "usage: %s [--repeat R] [--batch B] [--duration T] [--window A B] "
                           "[--gains d1 d2 z1 z2 s1 s2 k1 k2]\n",
                   argv[0]);
      return 2;
    }
  }
  Loop loop(g);
  const double dt = loop.dt;
  const long steps = std::lround(duration / dt);
  const long ka = std::lround(std::max(wa / dt, 0.0)), kb = std::lround(std::max(wb / dt, 0.0));
  Result r{};
  std::vector<double> ns;
  for (int i = 0; i < std::max(repeat, 1); ++i)
  {
    const auto start = std::chrono::steady_clock::now();
    for (int b = 0; b < batch; ++b)
      r = loop.run(steps, ka, kb);
    const std::chrono::duration<double, std::nano> took = std::chrono::steady_clock::now() - start;
    ns.push_back(took.count() / double(batch) / double(std::max(r.steps, 1L)));
  }
  std::sort(ns.begin(), ns.end());
  std::printf("{\"cost\": %.17g, \"q\": [%.17g, %.17g], \"qd\": [%.17g, %.17g], "
              "\"phi_hat\": [%.17g, %.17g], \"steps\": %ld, \"diverged\": %s, "
              "\"ns_per_step_min\": %.3f, \"ns_per_step_median\": %.3f, \"runs\": %zu}\n",
              r.cost, r.q[0], r.q[1], r.qd[0], r.qd[1], r.phi_hat[0], r.phi_hat[1], r.steps,
              r.diverged ? "true" : "false", ns.front(), ns[ns.size() / 2], ns.size());
  return 0;
}
