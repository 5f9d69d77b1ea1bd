#include "vegetation_nav/core/planning/ompl_problem.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/samplers/informed/PathLengthDirectInfSampler.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>

namespace vegetation_nav {
namespace planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {
Eigen::Vector2d stateXY(const ob::State* s, bool r2) {
  if (r2) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    return Eigen::Vector2d(v->values[0], v->values[1]);
  }
  const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
  return Eigen::Vector2d(se2->getX(), se2->getY());
}

// Exact segment checks over the field (r2): no sampling resolution to tune or to miss a cell.
class FieldMotionValidator : public ob::MotionValidator {
 public:
  FieldMotionValidator(const ob::SpaceInformationPtr& si, const CostField& f)
      : ob::MotionValidator(si), f_(f) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = f_.segmentValid(stateXY(s1, true), stateXY(s2, true));
    if (ok)
      ++valid_;
    else
      ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const Eigen::Vector2d a = stateXY(s1, true), b = stateXY(s2, true);
    if (f_.segmentValid(a, b)) {
      ++valid_;
      return true;
    }
    // Walk in half-cell steps to the last free point.
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * f_.resolution()))));
    double t_ok = 0.0;
    for (int k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      const Eigen::Vector2d p = a + t * (b - a);
      if (!f_.valid(p.x(), p.y()) || !f_.segmentValid(a + t_ok * (b - a), p)) break;
      t_ok = t;
    }
    if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, t_ok, last_valid.first);
    last_valid.second = t_ok;
    ++invalid_;
    return false;
  }

 private:
  const CostField& f_;
};
}  // namespace

// ------------------------------------------------------------------ objective
CostFieldObjective::CostFieldObjective(const ob::SpaceInformationPtr& si, const CostField& field,
                                       bool straight)
    : ob::OptimizationObjective(si), field_(field), straight_(straight) {
  description_ = "length + w * vegetation integral + unknown cost (CostField J)";
  setCostToGoHeuristic(&ob::goalRegionCostToGo);
}

Eigen::Vector2d CostFieldObjective::xy(const ob::State* s) const { return stateXY(s, straight_); }

ob::Cost CostFieldObjective::stateCost(const ob::State* s) const {
  const Eigen::Vector2d p = xy(s);
  int ix, iy;
  if (!field_.cellOf(p.x(), p.y(), &ix, &iy)) return infiniteCost();
  return ob::Cost(1.0 + field_.rate(ix, iy));
}

ob::Cost CostFieldObjective::motionCost(const ob::State* s1, const ob::State* s2) const {
  if (straight_) return ob::Cost(field_.segmentJ(xy(s1), xy(s2)));
  // Dubins: chords every half cell along the curve.
  const double d = si_->distance(s1, s2);
  const int n = std::max(1, static_cast<int>(std::ceil(d / (0.5 * field_.resolution()))));
  ob::State* tmp = si_->allocState();
  Eigen::Vector2d prev = xy(s1);
  double j = 0.0;
  for (int k = 1; k <= n && std::isfinite(j); ++k) {
    si_->getStateSpace()->interpolate(s1, s2, static_cast<double>(k) / n, tmp);
    const Eigen::Vector2d p = xy(tmp);
    j += field_.segmentJ(prev, p);
    prev = p;
  }
  si_->freeState(tmp);
  return ob::Cost(j);
}

ob::Cost CostFieldObjective::motionCostHeuristic(const ob::State* s1, const ob::State* s2) const {
  return ob::Cost(si_->distance(s1, s2));
}

ob::InformedSamplerPtr CostFieldObjective::allocInformedStateSampler(
    const ob::ProblemDefinitionPtr& probDefn, unsigned int maxNumberCalls) const {
  if (straight_) return std::make_shared<ob::PathLengthDirectInfSampler>(probDefn, maxNumberCalls);
  return ob::OptimizationObjective::allocInformedStateSampler(probDefn, maxNumberCalls);
}

// ------------------------------------------------------------------ problem
OmplProblem::OmplProblem(const CostField& field, const GlobalPlannerConfig& config,
                         const Pose2& start, const Pose2& goal)
    : field_(field), config_(config), start_(start), goal_(goal) {
  if (config.seed > 0) {
    // OMPL logs an error when re-seeded after its first random number; re-seeding still
    // restarts its seed generator, which is what a repeatable plan needs.
    ompl::msg::noOutputHandler();
    ompl::RNG::setSeed(config.seed);
    ompl::msg::restorePreviousOutputHandler();
  }
  const bool r2 = config.state_space == "r2";
  ob::StateSpacePtr space;
  if (r2) {
    auto rv = std::make_shared<ob::RealVectorStateSpace>(2);
    ob::RealVectorBounds b(2);
    b.setLow(0, field.originX());
    b.setLow(1, field.originY());
    b.setHigh(0, field.originX() + field.width() * field.resolution());
    b.setHigh(1, field.originY() + field.height() * field.resolution());
    rv->setBounds(b);
    space = rv;
  } else {
    auto du = std::make_shared<ob::DubinsStateSpace>(config.turning_radius_m, false);
    ob::RealVectorBounds b(2);
    b.setLow(0, field.originX());
    b.setLow(1, field.originY());
    b.setHigh(0, field.originX() + field.width() * field.resolution());
    b.setHigh(1, field.originY() + field.height() * field.resolution());
    du->setBounds(b);
    space = du;
  }
  ss_ = std::make_shared<og::SimpleSetup>(space);
  const ob::SpaceInformationPtr si = ss_->getSpaceInformation();
  const CostField* f = &field_;
  ss_->setStateValidityChecker([f, r2](const ob::State* s) {
    const Eigen::Vector2d p = stateXY(s, r2);
    return f->valid(p.x(), p.y());
  });
  if (r2) {
    si->setMotionValidator(std::make_shared<FieldMotionValidator>(si, field_));
  } else {
    si->setStateValidityCheckingResolution(
        std::min(0.5, 0.5 * field.resolution() / space->getMaximumExtent()));
  }
  ob::ScopedState<> s(space), g(space);
  if (r2) {
    s[0] = start.x;
    s[1] = start.y;
    g[0] = goal.x;
    g[1] = goal.y;
  } else {
    s->as<ob::SE2StateSpace::StateType>()->setXY(start.x, start.y);
    s->as<ob::SE2StateSpace::StateType>()->setYaw(start.yaw);
    g->as<ob::SE2StateSpace::StateType>()->setXY(goal.x, goal.y);
    g->as<ob::SE2StateSpace::StateType>()->setYaw(std::isfinite(goal.yaw) ? goal.yaw : 0.0);
  }
  ss_->setStartAndGoalStates(s, g, config.goal_tolerance_m);
  ss_->setOptimizationObjective(std::make_shared<CostFieldObjective>(si, field_, r2));
}

ob::PlannerPtr OmplProblem::makePlanner(const std::string& name) const {
  const ob::SpaceInformationPtr si = ss_->getSpaceInformation();
  if (name == "rrtstar") {
    auto p = std::make_shared<og::RRTstar>(si);
    if (config_.range_m > 0) p->setRange(config_.range_m);
    return p;
  }
  if (name == "informed_rrtstar") {
    auto p = std::make_shared<og::InformedRRTstar>(si);
    if (config_.range_m > 0) p->setRange(config_.range_m);
    return p;
  }
  // OMPL's default BIT* is the k-nearest variant, which must carry that name
  if (name == "bitstar") {
    auto p = std::make_shared<og::BITstar>(si, "kBITstar");
    // Graph pruning in OMPL < 1.7 can prune the goal of the current solution, and publishing
    // that solution then dereferences a pruned vertex (ompl#949, fixed by ompl#1070 in 2023;
    // Debian 12 and Noetic ship 1.5 / 1.4). Seen here as a nodelet manager SIGSEGV in
    // BITstar::bestPathFromGoalToStart during a replan. Solves are time-budgeted, so the
    // unpruned graph's growth is bounded.
    p->setPruning(false);
    return p;
  }
  if (name == "prmstar") return std::make_shared<og::PRMstar>(si);
  return nullptr;
}

void OmplProblem::extract(const og::PathGeometric& p, OmplOutcome* out) const {
  const bool r2 = config_.state_space == "r2";
  out->path.clear();
  out->poses.clear();
  if (r2) {
    for (size_t i = 0; i < p.getStateCount(); ++i) out->path.push_back(stateXY(p.getState(i), true));
    const Eigen::Vector2d g(goal_.x, goal_.y);
    if (!out->path.empty() && (out->path.back() - g).norm() > 1e-9 &&
        (out->path.back() - g).norm() <= config_.goal_tolerance_m + 1e-9 &&
        field_.segmentValid(out->path.back(), g))
      out->path.push_back(g);
    return;
  }
  og::PathGeometric dense(p);
  const double len = dense.length();
  dense.interpolate(std::max<unsigned>(
      2, static_cast<unsigned>(std::ceil(len / (0.5 * field_.resolution()))) + 1));
  for (size_t i = 0; i < dense.getStateCount(); ++i) {
    const auto* s = dense.getState(i)->as<ob::SE2StateSpace::StateType>();
    out->path.emplace_back(s->getX(), s->getY());
    Pose2 q;
    q.x = s->getX();
    q.y = s->getY();
    q.yaw = s->getYaw();
    out->poses.push_back(q);
  }
}

int OmplProblem::shortcutVertices(og::PathGeometric* path) const {
  // Greedy from each vertex to the farthest later vertex whose direct motion is valid and no
  // more expensive than the piece it replaces (curved spaces: CostField segments do not apply).
  const ob::SpaceInformationPtr si = ss_->getSpaceInformation();
  const ob::OptimizationObjectivePtr obj = ss_->getOptimizationObjective();
  std::vector<ob::State*>& st = path->getStates();
  int removed = 0;
  for (size_t i = 0; i + 2 < st.size(); ++i) {
    std::vector<double> along(st.size(), 0.0);
    for (size_t k = i + 1; k < st.size(); ++k)
      along[k] = along[k - 1] + obj->motionCost(st[k - 1], st[k]).value();
    for (size_t j = st.size() - 1; j > i + 1; --j) {
      if (!si->checkMotion(st[i], st[j])) continue;
      if (!(obj->motionCost(st[i], st[j]).value() <= along[j] * (1 + 1e-12))) continue;
      for (size_t k = i + 1; k < j; ++k) si->freeState(st[k]);
      st.erase(st.begin() + i + 1, st.begin() + j);
      removed += static_cast<int>(j - i - 1);
      break;
    }
  }
  return removed;
}

OmplOutcome OmplProblem::solve() {
  OmplOutcome out;
  ob::PlannerPtr planner = makePlanner(config_.planner);
  ss_->setPlanner(planner);
  ss_->setup();
  const ob::ProblemDefinitionPtr pdef = ss_->getProblemDefinition();
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  std::atomic<long> iterations{0};
  std::atomic<bool> have_first{false};
  std::mutex first_mutex;
  double first = std::numeric_limits<double>::quiet_NaN();
  const double budget = config_.time_budget_s;
  const long max_it = config_.max_iterations;
  const bool stop_first = config_.stop_at_first_solution;
  // BIT* and PRM* hand their solution to the problem definition only when they return, so the
  // first solution is seen through the planner's "best cost" progress property (all four
  // planners have one; it reads inf until a solution exists).
  ob::Planner::PlannerProgressProperty best_cost;
  for (const auto& kv : planner->getPlannerProgressProperties())
    if (kv.first.rfind("best cost", 0) == 0) best_cost = kv.second;
  // PRM* calls this from two threads: the first-solution state is guarded.
  ob::PlannerTerminationCondition ptc([&]() {
    const long it = ++iterations;
    const double el = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!have_first.load()) {
      std::lock_guard<std::mutex> lock(first_mutex);
      if (!have_first.load()) {
        bool found = false;
        if (best_cost) {
          const std::string v = best_cost();
          char* end = nullptr;
          const double c = std::strtod(v.c_str(), &end);
          found = end != v.c_str() && std::isfinite(c);
        } else {
          found = pdef->hasExactSolution();
        }
        if (found) {
          first = el;
          have_first = true;
        }
      }
    }
    if (stop_first && have_first.load()) return true;
    if (max_it > 0 && it >= max_it) return true;
    return el >= budget;
  });
  ss_->solve(ptc);
  out.solve_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  out.iterations = iterations.load();
  out.exact = pdef->hasExactSolution();
  out.approximate = !out.exact && pdef->hasApproximateSolution();
  if (out.exact && !have_first.load()) first = out.solve_time_s;  // found in the last iteration
  out.first_solution_s = out.exact ? first : std::numeric_limits<double>::quiet_NaN();
  if (out.exact || out.approximate) {
    const ob::PathPtr path = pdef->getSolutionPath();
    const auto* pg = path ? path->as<og::PathGeometric>() : nullptr;
    if (pg && pg->getStateCount() > 0) {
      if (config_.simplify && config_.state_space != "r2" && out.exact) {
        og::PathGeometric copy(*pg);
        shortcutVertices(&copy);
        extract(copy, &out);
      } else {
        extract(*pg, &out);
      }
      if (out.approximate) out.goal_distance = pdef->getSolutionDifference();
    } else {
      out.exact = out.approximate = false;
    }
  }
  return out;
}

}  // namespace planning
}  // namespace vegetation_nav
