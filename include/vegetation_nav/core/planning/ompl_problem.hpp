#pragma once
/// @file The OMPL side of the GlobalPlanner: a SimpleSetup over a CostField (state space,
/// validity, exact motion validator, the cost objective, planner by name). Includes OMPL:
/// only planning/ sources and tools that benchmark OMPL include it (global_planner.hpp does
/// not). Uses only API present in both OMPL 1.4 (Noetic) and 1.5 (Debian 12).
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "vegetation_nav/core/planning/cost_field.hpp"
#include "vegetation_nav/core/planning/global_planner.hpp"

namespace vegetation_nav {
namespace planning {

/// J of CostField as an OMPL objective: motionCost is the exact cell integral of a straight
/// motion (r2) or of the Dubins curve sampled every half cell (dubins); the heuristics are the
/// state-space distance (J >= length), so informed samplers and BIT* stay admissible.
/// (OMPL's MultiOptimizationObjective of PathLength + StateCostIntegral has the same value
/// but no motion-cost heuristic and a trapezoid integral that steps over thin strips.)
class CostFieldObjective : public ompl::base::OptimizationObjective {
 public:
  CostFieldObjective(const ompl::base::SpaceInformationPtr& si, const CostField& field,
                     bool straight);
  /// The density (1 + rate) [cost/m] of the state's cell.
  ompl::base::Cost stateCost(const ompl::base::State* s) const override;
  ompl::base::Cost motionCost(const ompl::base::State* s1,
                              const ompl::base::State* s2) const override;
  ompl::base::Cost motionCostHeuristic(const ompl::base::State* s1,
                                       const ompl::base::State* s2) const override;
  /// r2: OMPL's direct ellipse sampler of path length (a superset of J's informed set).
  ompl::base::InformedSamplerPtr allocInformedStateSampler(
      const ompl::base::ProblemDefinitionPtr& probDefn, unsigned int maxNumberCalls) const override;

 private:
  Eigen::Vector2d xy(const ompl::base::State* s) const;
  const CostField& field_;
  bool straight_;
};

struct OmplOutcome {
  bool exact = false;
  bool approximate = false;
  std::vector<Eigen::Vector2d> path;  ///< r2: OMPL's vertices (+ the exact goal); dubins: dense
  std::vector<Pose2> poses;           ///< dubins: dense poses with the curves' headings
  double solve_time_s = 0.0;
  double first_solution_s = 0.0;  ///< NaN if no exact solution
  double goal_distance = 0.0;     ///< [m] of an approximate solution
  long iterations = 0;            ///< termination-condition checks
};

class OmplProblem {
 public:
  /// Seeds OMPL first when config.seed > 0. The field must outlive the problem.
  OmplProblem(const CostField& field, const GlobalPlannerConfig& config, const Pose2& start,
              const Pose2& goal);
  ompl::geometric::SimpleSetup& setup() { return *ss_; }
  /// A planner of plannerNames() on this problem's space (configured: range).
  ompl::base::PlannerPtr makePlanner(const std::string& name) const;
  /// Solves with config.planner under the budget / iteration / first-solution conditions.
  OmplOutcome solve();
  /// Converts an OMPL path into outcome path/poses (r2: appends the exact goal if the last
  /// state lies within the goal tolerance and the final segment is valid).
  void extract(const ompl::geometric::PathGeometric& p, OmplOutcome* out) const;
  /// Cost-aware vertex shortcutting with OMPL's own motions (dubins); returns vertices removed.
  int shortcutVertices(ompl::geometric::PathGeometric* path) const;

 private:
  const CostField& field_;
  GlobalPlannerConfig config_;
  Pose2 start_, goal_;
  std::shared_ptr<ompl::geometric::SimpleSetup> ss_;
};

}  // namespace planning
}  // namespace vegetation_nav
