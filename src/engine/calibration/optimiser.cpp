// NLopt (C API) around a batch evaluator. The search runs in the unit cube (each parameter mapped
// linearly or logarithmically from its bounds) so that one x tolerance fits every parameter.
#include "soil_dem/calibration/optimiser.h"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "soil_dem/core/types.h"

namespace soil_dem::calibration {

namespace {

// A failed run is no figure: the search is steered away from it by a cost far above any reachable
// objective (NLopt's local methods cannot take NaN).
constexpr double kFailedObjective = 1e12;

double to_value(const Parameter& p, double u) {
  u = std::clamp(u, 0.0, 1.0);
  if (p.scale == ParameterScale::log) return p.min * std::pow(p.max / p.min, u);
  return p.min + u * (p.max - p.min);
}

double to_unit(const Parameter& p, double v) {
  if (p.scale == ParameterScale::log) return std::log(v / p.min) / std::log(p.max / p.min);
  return (v - p.min) / (p.max - p.min);
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.5g", v);
  return buf;
}

std::string point_text(const TargetsConfig& cfg, const std::vector<double>& x) {
  std::string s;
  for (std::size_t i = 0; i < x.size(); ++i) s += (i ? ", " : "") + cfg.parameters[i].name + " = " + fmt(x[i]);
  return s;
}

nlopt_algorithm algorithm(const std::string& name) {
  if (name == "LN_COBYLA") return NLOPT_LN_COBYLA;
  if (name == "LN_NELDERMEAD") return NLOPT_LN_NELDERMEAD;
  if (name == "LN_SBPLX") return NLOPT_LN_SBPLX;
  return NLOPT_LN_BOBYQA;
}

class Loop {
 public:
  Loop(const TargetsConfig& cfg, const BatchEvaluator& ev, const std::function<void(const Evaluation&)>& cb)
      : cfg_(cfg), evaluate_(ev), on_eval_(cb) {}

  // Evaluates the points not seen before in one batch; returns their history indices in order.
  std::vector<int> run(const std::vector<std::vector<double>>& points, const std::string& phase) {
    std::vector<int> idx(points.size(), -1);
    std::vector<std::vector<double>> fresh;
    std::vector<std::size_t> fresh_pos;
    for (std::size_t k = 0; k < points.size(); ++k) {
      auto it = cache_.find(key(points[k]));
      if (it == cache_.end()) {
        fresh.push_back(points[k]);
        fresh_pos.push_back(k);
      }
    }
    std::vector<EvalResult> results;
    if (!fresh.empty()) results = evaluate_(fresh);
    if (results.size() != fresh.size()) throw Error("calibration: the evaluator answered the wrong number of points");
    std::size_t f = 0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      Evaluation e;
      e.index = static_cast<int>(history_.size());
      e.phase = phase;
      e.x = points[k];
      auto it = cache_.find(key(points[k]));
      if (f < fresh_pos.size() && fresh_pos[f] == k && it == cache_.end()) {
        e.result = results[f++];
      } else {
        e.result = history_[it->second].result;
        e.result.wall_s = 0;
        e.cached = true;
      }
      if (e.result.ok && e.result.figures.size() != cfg_.targets.size())
        throw Error("calibration: an evaluation returned the wrong number of figures");
      e.objective = e.result.ok ? objective(cfg_, e.result.figures) : kFailedObjective;
      if (!e.cached) cache_[key(points[k])] = e.index;
      history_.push_back(e);
      if (on_eval_) on_eval_(history_.back());
      idx[k] = e.index;
    }
    return idx;
  }

  const std::vector<Evaluation>& history() const { return history_; }
  std::vector<Evaluation>& history() { return history_; }

 private:
  // Points equal to 9 significant digits are the same run: NLopt revisits points, and the CLI
  // writes the values with that precision anyway.
  std::string key(const std::vector<double>& x) const {
    std::string k;
    char buf[40];
    for (double v : x) {
      std::snprintf(buf, sizeof buf, "%.9g;", v);
      k += buf;
    }
    return k;
  }

  const TargetsConfig& cfg_;
  const BatchEvaluator& evaluate_;
  const std::function<void(const Evaluation&)>& on_eval_;
  std::vector<Evaluation> history_;
  std::map<std::string, int> cache_;
};

struct SearchContext {
  const TargetsConfig* cfg;
  Loop* loop;
  nlopt_opt opt;
  int budget;
  bool reached = false;
};

double nlopt_objective(unsigned n, const double* u, double* grad, void* data) {
  (void)grad;  // derivative-free algorithms only
  auto* c = static_cast<SearchContext*>(data);
  std::vector<double> x(n);
  for (unsigned i = 0; i < n; ++i) x[i] = to_value(c->cfg->parameters[i], u[i]);
  const int before = static_cast<int>(c->loop->history().size());
  const Evaluation& e = c->loop->history()[c->loop->run({x}, "search").front()];
  if (e.result.ok && reached(*c->cfg, e.result.figures)) {
    c->reached = true;
    nlopt_force_stop(c->opt);
  }
  if (before + 1 >= c->budget) nlopt_force_stop(c->opt);
  return e.objective;
}

std::vector<std::vector<double>> corners(const TargetsConfig& cfg) {
  const std::size_t n = cfg.parameters.size();
  std::vector<std::vector<double>> pts;
  for (std::size_t m = 0; m < (std::size_t{1} << n); ++m) {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = (m >> i) & 1 ? cfg.parameters[i].max : cfg.parameters[i].min;
    pts.push_back(x);
  }
  return pts;
}


// A stress or modulus is p times a function of E / p (Obermayr & Dressler n.d.), close to a
// power law: its logarithm interpolates linearly in log E. Angles interpolate as they are.
bool interpolate_log(const Target& t) { return t.property->log_scale; }

// First guess with 2-3 parameters, or one with several targets: each target's figure interpolated multilinearly between the
// bracket's corners (the figures are monotone and, seed 001, nearly separable: friction sets
// the strength, the modulus the stiffness), and the objective of that surrogate minimised on a
// grid of the unit cube. No runs: the corners are already paid for.
std::vector<double> surrogate_guess(const TargetsConfig& cfg, const std::vector<const Evaluation*>& corner) {
  const std::size_t n = cfg.parameters.size();
  const int steps = n == 1 ? 1000 : n == 2 ? 100 : 40;
  std::vector<double> best(n, 0.5), u(n);
  double best_obj = std::numeric_limits<double>::infinity();
  std::vector<int> i(n, 0);
  while (true) {
    for (std::size_t d = 0; d < n; ++d) u[d] = static_cast<double>(i[d]) / steps;
    double obj = 0;
    for (std::size_t k = 0; k < cfg.targets.size(); ++k) {
      const bool lg = interpolate_log(cfg.targets[k]);
      double f = 0;
      for (std::size_t m = 0; m < corner.size(); ++m) {
        double w = 1;
        for (std::size_t d = 0; d < n; ++d) w *= (m >> d) & 1 ? u[d] : 1 - u[d];
        const double v = corner[m]->result.figures[k];
        f += w * (lg ? std::log(std::max(v, 1e-300)) : v);
      }
      if (lg) f = std::exp(f);
      const double r = (f - cfg.targets[k].value) / cfg.targets[k].tolerance;
      obj += r * r;
    }
    if (obj < best_obj) {
      best_obj = obj;
      best = u;
    }
    std::size_t d = 0;
    while (d < n && ++i[d] > steps) i[d++] = 0;
    if (d == n) break;
  }
  for (double& b : best) b = std::clamp(b, 0.02, 0.98);
  return best;
}

}  // namespace

double objective(const TargetsConfig& cfg, const std::vector<double>& figures) {
  double s = 0;
  for (std::size_t k = 0; k < cfg.targets.size(); ++k) {
    const double r = (figures[k] - cfg.targets[k].value) / cfg.targets[k].tolerance;
    s += r * r;
  }
  return s / static_cast<double>(cfg.targets.size());
}

bool reached(const TargetsConfig& cfg, const std::vector<double>& figures) {
  for (std::size_t k = 0; k < cfg.targets.size(); ++k)
    if (!(std::abs(figures[k] - cfg.targets[k].value) <= cfg.targets[k].tolerance)) return false;
  return true;
}

CalibrationResult calibrate(const TargetsConfig& cfg, const BatchEvaluator& evaluate,
                            const std::function<void(const Evaluation&)>& on_evaluation) {
  CalibrationResult out;
  Loop loop(cfg, evaluate, on_evaluation);
  const std::size_t n = cfg.parameters.size();
  std::vector<double> u0(n, 0.5);
  for (std::size_t i = 0; i < n; ++i)
    if (cfg.parameters[i].initial) u0[i] = to_unit(cfg.parameters[i], *cfg.parameters[i].initial);
  std::ostringstream report;

  if (cfg.bracket) {
    const std::vector<int> idx = loop.run(corners(cfg), "bracket");
    for (int i : idx) {
      const Evaluation& e = loop.history()[i];
      if (!e.result.ok) {
        out.status = Status::failed;
        out.history = loop.history();
        out.report = "the bracket run at " + point_text(cfg, e.x) + " failed: " + e.result.error + "\n";
        return out;
      }
    }
    // A target outside the span of the corners' figures is out of reach when each figure is
    // monotone in each parameter (seed 001: friction angle grows with micro friction; docs).
    bool all_reachable = true;
    for (std::size_t k = 0; k < cfg.targets.size(); ++k) {
      const Target& t = cfg.targets[k];
      int lo = idx.front(), hi = idx.front();
      for (int i : idx) {
        if (loop.history()[i].result.figures[k] < loop.history()[lo].result.figures[k]) lo = i;
        if (loop.history()[i].result.figures[k] > loop.history()[hi].result.figures[k]) hi = i;
      }
      const double flo = loop.history()[lo].result.figures[k], fhi = loop.history()[hi].result.figures[k];
      if (t.value + t.tolerance < flo || t.value - t.tolerance > fhi) {
        all_reachable = false;
        const bool above = t.value > fhi;
        const int closest = above ? hi : lo;
        report << "targets." << k << " (" << target_text(cfg, t) << "): out of the model's reach: over the bounds the figure spans "
               << fmt(flo) << " to " << fmt(fhi) << "; the closest, " << fmt(loop.history()[closest].result.figures[k])
               << ", is at the bound " << point_text(cfg, loop.history()[closest].x) << "\n";
      }
    }
    if (!all_reachable) {
      out.status = Status::unreachable;
      out.history = loop.history();
      out.report = report.str();
      return out;
    }
    // One parameter and one target: the first guess interpolates it between the two bounds (its
    // figure is monotone there); with more of either, the bracket's surrogate, which weighs
    // every target by its tolerance as the objective does. On a log scale
    // the interpolation is in log-log: a stiffness is a power of the micro modulus (Obermayr &
    // Dressler n.d.: the response depends on E / p alone), which this then hits at once.
    if (n == 1 && cfg.targets.size() == 1 && !cfg.parameters[0].initial) {
      double f0 = loop.history()[idx[0]].result.figures[0], f1 = loop.history()[idx[1]].result.figures[0];
      double v = cfg.targets[0].value;
      if (cfg.parameters[0].scale == ParameterScale::log && f0 > 0 && f1 > 0 && v > 0) {
        f0 = std::log(f0);
        f1 = std::log(f1);
        v = std::log(v);
      }
      if (f1 != f0) u0[0] = std::clamp((v - f0) / (f1 - f0), 0.02, 0.98);
    }
    if (n > 1 || cfg.targets.size() > 1) {
      std::vector<const Evaluation*> corner;
      for (int i : idx) corner.push_back(&loop.history()[i]);
      const std::vector<double> g = surrogate_guess(cfg, corner);
      for (std::size_t d = 0; d < n; ++d)
        if (!cfg.parameters[d].initial) u0[d] = g[d];
    }
    for (int i : idx)
      if (reached(cfg, loop.history()[i].result.figures)) u0.clear();  // a bound already fits
  }

  if (!u0.empty() && static_cast<int>(loop.history().size()) < cfg.optimiser.max_evaluations) {
    nlopt_opt opt = nlopt_create(algorithm(cfg.optimiser.algorithm), static_cast<unsigned>(n));
    std::vector<double> lo(n, 0.0), hi(n, 1.0);
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    SearchContext ctx{&cfg, &loop, opt, cfg.optimiser.max_evaluations};
    nlopt_set_min_objective(opt, nlopt_objective, &ctx);
    nlopt_set_xtol_abs1(opt, cfg.optimiser.x_tolerance);
    nlopt_set_maxeval(opt, cfg.optimiser.max_evaluations - static_cast<int>(loop.history().size()));
    // The first step spans a quarter of the range: the bracket already fixed the scale.
    std::vector<double> step(n, 0.25);
    nlopt_set_initial_step(opt, step.data());
    double fmin = 0;
    const nlopt_result rc = nlopt_optimize(opt, u0.data(), &fmin);
    nlopt_destroy(opt);
    if (rc < 0 && rc != NLOPT_FORCED_STOP && rc != NLOPT_ROUNDOFF_LIMITED)
      report << "NLopt " << cfg.optimiser.algorithm << " stopped with code " << static_cast<int>(rc) << "\n";
  }

  out.history = loop.history();
  for (const Evaluation& e : out.history)
    if (e.result.ok && (out.best < 0 || e.objective < out.history[out.best].objective)) out.best = e.index;
  if (out.best < 0) {
    out.status = Status::failed;
    out.report = report.str() + "no evaluation succeeded\n";
    return out;
  }
  const Evaluation& b = out.history[out.best];
  out.status = reached(cfg, b.result.figures) ? Status::reached : Status::not_reached;
  if (out.status == Status::reached) {
    report << "reached after " << out.history.size() << " evaluations: " << point_text(cfg, b.x) << "\n";
  } else {
    report << "not reached within " << out.history.size() << " evaluations (optimiser.max_evaluations "
           << cfg.optimiser.max_evaluations << "); the closest point, " << point_text(cfg, b.x) << ", gives:\n";
  }
  for (std::size_t k = 0; k < cfg.targets.size(); ++k) {
    const double d = b.result.figures[k] - cfg.targets[k].value;
    report << "  targets." << k << " " << target_text(cfg, cfg.targets[k]) << ": " << fmt(b.result.figures[k])
           << (std::abs(d) <= cfg.targets[k].tolerance ? " (within)" : " (off by " + fmt(d) + ")") << "\n";
  }
  if (out.status == Status::not_reached) {
    // A closest point pinned at a bound means the search wanted to go past it: the targets (or
    // their combination) lie beyond the box, not merely beyond the budget.
    for (std::size_t i = 0; i < n; ++i) {
      const double u = to_unit(cfg.parameters[i], b.x[i]);
      const double tol = std::max(cfg.optimiser.x_tolerance, 1e-9);
      if (u <= tol || u >= 1 - tol)
        report << "  " << cfg.parameters[i].name << " is at its bound " << (u <= tol ? "min" : "max") << " = "
               << fmt(u <= tol ? cfg.parameters[i].min : cfg.parameters[i].max)
               << ": widen it, or the targets are beyond this model\n";
    }
  }
  out.report = report.str();
  return out;
}

void write_history_csv(const std::string& path, const TargetsConfig& cfg, const std::vector<Evaluation>& history) {
  std::ofstream f(path);
  if (!f) throw Error(path + ": cannot write");
  f.precision(10);
  f << "index,phase";
  for (const Parameter& p : cfg.parameters) f << "," << p.name;
  for (std::size_t k = 0; k < cfg.targets.size(); ++k) f << ",target" << k << "_" << cfg.targets[k].property->name;
  f << ",objective,wall_s,cached,error\n";
  for (const Evaluation& e : history) {
    f << e.index << "," << e.phase;
    for (double v : e.x) f << "," << v;
    for (std::size_t k = 0; k < cfg.targets.size(); ++k) {
      if (e.result.ok) f << "," << e.result.figures[k];
      else f << ",";
    }
    std::string err = e.result.error;
    std::replace(err.begin(), err.end(), ',', ';');
    std::replace(err.begin(), err.end(), '\n', ' ');
    f << ",";
    if (e.result.ok) f << e.objective;
    f << "," << e.result.wall_s << "," << (e.cached ? 1 : 0) << "," << err << "\n";
  }
  if (!f) throw Error(path + ": write failed");
}

}  // namespace soil_dem::calibration
