// Pinocchio's C++ cost per call on UR5 and Panda (CRBA, RNEA, ABA, an RK4 step with four ABA
// calls): the peer of sbfc's `dynamics` bench for scripts/bench_peers.py, and the "C++ call" of
// crates/sbfc-py/benches/bench_bindings.py (one chunk per `time`). Both build it against the
// pip-installed Pinocchio (site-packages/cmeel.prefix) so that it runs the code the Python
// bindings run: rnea, crba and aba are the instantiations in libpinocchio_default
// (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION), reached through Eigen::Ref arguments.
//
// Usage: pinocchio_peer MODEL   (a model written by Python's pinocchio.Model.saveToBinary, so
// that both sides time the very same model: reduced, gravity set)
// Prints "nq nv", then answers each line on stdin:
//   time OP CALLS CHUNKS q... v... x...  ->  "min median" ns per call over CHUNKS chunks of CALLS
//   eval OP q... v... x...               ->  the result, row-major
// OP: rnea (x = a), crba (x unused; as the Python binding does it: M zeroed, CRBA, the lower
// triangle filled from the upper one, as sbfc's mass_matrix returns the full matrix), aba
// (x = tau), rk4: one classic RK4 step of (q, v) over h = 1e-4 s with tau = x held, q̈ = aba at
// each stage's own state (the dynamics of a 10 kHz closed-loop step; the result is q, v after).

#include <algorithm>
#include <chrono>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/rnea.hpp"
#include "pinocchio/serialization.hpp"

namespace pin = pinocchio;
using Ref = Eigen::Ref<const Eigen::VectorXd>;

// Keeps the compiler from dropping or merging calls whose results look unused.
static inline void clobber(const void * p) { asm volatile("" : : "g"(p) : "memory"); }

// Buffers of the RK4 step, sized once.
struct Rk4
{
  Eigen::VectorXd qs, vs, a, v_sum, a_sum, out;
  explicit Rk4(long n) : qs(n), vs(n), a(n), v_sum(n), a_sum(n), out(2 * n) {}
};

// Revolute joints only (nq = nv, as UR5 and Panda): q + h v is the configuration update.
static const double * rk4(const pin::Model & model, pin::Data & data, Rk4 & w, const Ref & q,
                          const Ref & v, const Ref & tau)
{
  const double h = 1e-4;
  w.a = pin::aba(model, data, q, v, tau, pin::Convention::LOCAL);
  w.vs = v;
  w.v_sum = v;
  w.a_sum = w.a;
  const double c[3] = {0.5, 0.5, 1.0}, wt[3] = {2.0, 2.0, 1.0};
  for (int j = 0; j < 3; ++j)
  {
    const double ch = c[j] * h;
    w.qs = q + ch * w.vs;
    w.vs = v + ch * w.a;
    w.a = pin::aba(model, data, Ref(w.qs), Ref(w.vs), tau, pin::Convention::LOCAL);
    w.v_sum += wt[j] * w.vs;
    w.a_sum += wt[j] * w.a;
  }
  const long n = model.nv;
  w.out.head(n) = q + h / 6.0 * w.v_sum;
  w.out.tail(n) = v + h / 6.0 * w.a_sum;
  return w.out.data();
}

static const double * call(const std::string & op, const pin::Model & model, pin::Data & data,
                           Rk4 & w, const Ref & q, const Ref & v, const Ref & x)
{
  if (op == "rnea")
    return pin::rnea(model, data, q, v, x).data();
  if (op == "aba")
    return pin::aba(model, data, q, v, x, pin::Convention::LOCAL).data();
  if (op == "rk4")
    return rk4(model, data, w, q, v, x);
  // crba: what pinocchio.crba does before returning M (bindings/python/algorithm/expose-crba.cpp)
  data.M.setZero();
  pin::crba(model, data, q, pin::Convention::LOCAL);
  data.M.triangularView<Eigen::StrictlyLower>() =
    data.M.transpose().triangularView<Eigen::StrictlyLower>();
  return data.M.data();
}

int main(int argc, char ** argv)
{
  if (argc != 2)
  {
    std::cerr << "usage: pinocchio_peer MODEL\n";
    return 2;
  }
  pin::Model model;
  model.loadFromBinary(argv[1]);
  pin::Data data(model);
  Rk4 w(model.nv);
  std::cout << model.nq << " " << model.nv << std::endl;
  if (model.nq != model.nv)
  {
    std::cerr << "pinocchio_peer: nq != nv (rk4 assumes revolute joints)\n";
    return 2;
  }

  Eigen::VectorXd q(model.nq), v(model.nv), x(model.nv);
  std::string line;
  while (std::getline(std::cin, line))
  {
    std::istringstream in(line);
    std::string what, op;
    long calls = 1, chunks = 1;
    in >> what >> op;
    if (what == "time")
      in >> calls >> chunks;
    for (auto * vec : {&q, &v, &x})
      for (Eigen::Index i = 0; i < vec->size(); ++i)
        in >> (*vec)[i];
    if (!in || (op != "rnea" && op != "crba" && op != "aba" && op != "rk4") || calls < 1 ||
        chunks < 1)
    {
      std::cout << "error: bad request" << std::endl;
      continue;
    }
    const Ref rq(q), rv(v), rx(x);
    if (what == "eval")
    {
      const double * out = call(op, model, data, w, rq, rv, rx);
      const long k = op == "crba" ? model.nv * model.nv : op == "rk4" ? 2 * model.nv : model.nv;
      std::cout.precision(17);
      for (long i = 0; i < k; ++i)
        std::cout << out[i] << (i + 1 < k ? " " : "\n");
      std::cout.flush();
      continue;
    }
    call(op, model, data, w, rq, rv, rx); // warm
    std::vector<double> ns;
    for (long c = 0; c < chunks; ++c)
    {
      const auto start = std::chrono::steady_clock::now();
      for (long i = 0; i < calls; ++i)
        clobber(call(op, model, data, w, rq, rv, rx));
      const std::chrono::duration<double, std::nano> took =
        std::chrono::steady_clock::now() - start;
      ns.push_back(took.count() / double(calls));
    }
    std::sort(ns.begin(), ns.end());
    std::cout.precision(6);
    std::cout << ns.front() << " " << ns[ns.size() / 2] << std::endl;
  }
  return 0;
}
