#include "mkpose/skeleton/fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "mkpose/skeleton/fit_cost.h"
#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {

FitOptions LandmarkFitOptions() {
  FitOptions o;
  o.intersection_between_arms = true;
  o.bent_elbow_ring_weight = 1;
  o.head_on_sphere = false;
  o.toe_angle_deg = 0;
  o.wrist_straight_weight = 0;
  o.surface_weight = 0;
  o.surface_rule = "axis";
  o.surface_labels = false;
  o.head_centroid_weight = 0;
  return o;
}

std::vector<std::pair<int, int>> IntersectionTermPairs(
    const std::vector<std::pair<int, int>>& pairs, const FitOptions& options) {
  if (options.intersection_between_arms) return pairs;
  std::vector<std::pair<int, int>> out;
  for (const auto& [i, j] : pairs)
    if (!(IsArmSegment(i) && IsArmSegment(j))) out.emplace_back(i, j);
  return out;
}

bool FitOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GE(max_iterations, 1);
  MKPOSE_CHECK_OPTION_GT(function_tolerance, 0.0);
  MKPOSE_CHECK_OPTION_GT(gradient_tolerance, 0.0);
  MKPOSE_CHECK_OPTION_GT(parameter_tolerance, 0.0);
  MKPOSE_CHECK_OPTION_GE(primary_weight, 0.0);
  MKPOSE_CHECK_OPTION_GE(secondary_weight, 0.0);
  MKPOSE_CHECK_OPTION_GE(intersection_weight, 0.0);
  MKPOSE_CHECK_OPTION_GE(temporal_weight, 0.0);
  MKPOSE_CHECK_OPTION_GE(spine_straight_weight, 0.0);
  MKPOSE_CHECK_OPTION_GE(trunk_temporal_weight, 0.0);
  MKPOSE_CHECK_OPTION(elbow_ring_along_share >= 0 && elbow_ring_along_share <= 1,
                      elbow_ring_along_share, "in [0, 1]");
  MKPOSE_CHECK_OPTION_GE(bent_elbow_ring_weight, 0.0);
  MKPOSE_CHECK_OPTION_GE(head_centroid_weight, 0.0);
  MKPOSE_CHECK_OPTION_GE(head_centroid_min_points, 1);
  MKPOSE_CHECK_OPTION(toe_angle_deg >= 0 && toe_angle_deg <= 90, toe_angle_deg,
                      "in [0, 90]");
  MKPOSE_CHECK_OPTION(elbow_ring_min_bend_rad >= 0 && elbow_ring_min_bend_rad < M_PI,
                      elbow_ring_min_bend_rad, "in [0, pi) rad");
  MKPOSE_CHECK_OPTION_GE(wrist_straight_weight, 0.0);
  MKPOSE_CHECK_OPTION_GE(surface_weight, 0.0);
  MKPOSE_CHECK_OPTION_GE(surface_samples, 1);
  MKPOSE_CHECK_OPTION(surface_rule == "axis" || surface_rule == "surface", surface_rule,
                      "axis or surface");
  MKPOSE_CHECK_OPTION(trunk_half_flat_m >= 0 && trunk_half_flat_m <= 0.2,
                      trunk_half_flat_m, "in [0, 0.2] m");
  MKPOSE_CHECK_OPTION_GE(landmark_loss_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(length_prior_weight, 0.0);
  MKPOSE_CHECK_OPTION_GT(min_length_scale, 0.0);
  MKPOSE_CHECK_OPTION_LE(min_length_scale, 1.0);
  MKPOSE_CHECK_OPTION_GE(max_length_scale, 1.0);
  return true;
}

void FitOptions::Register(OptionRegistry* r, const std::string& p) {
  r->Add(p + "max_iterations", &max_iterations, "Levenberg-Marquardt iterations per fit");
  r->Add(p + "function_tolerance", &function_tolerance,
         "LM: relative cost change to stop");
  r->Add(p + "gradient_tolerance", &gradient_tolerance, "LM: gradient max norm to stop");
  r->Add(p + "parameter_tolerance", &parameter_tolerance, "LM: relative step to stop");
  r->Add(p + "primary_weight", &primary_weight,
         "eq. (1): weight of head/hand/foot landmarks");
  r->Add(p + "secondary_weight", &secondary_weight,
         "eq. (1): weight of secondary landmarks");
  r->Add(p + "intersection_weight", &intersection_weight,
         "eq. (1): weight of the capsule intersection term");
  r->Add(p + "intersection_between_arms", &intersection_between_arms,
         "eq. (1): the intersection term between two arm segments (true = paper)");
  r->Add(p + "temporal_weight", &temporal_weight,
         "beyond eq. (1): pull of joint angles to the start posture (0 = paper)");
  r->Add(p + "spine_straight_weight", &spine_straight_weight,
         "beyond eq. (1): pull of the spine toward straight (0 = paper)");
  r->Add(p + "trunk_temporal_weight", &trunk_temporal_weight,
         "beyond eq. (1): further pull of the root rotation and the spine to the "
         "start posture (0 = off)");
  r->Add(p + "trunk_half_flat_m", &trunk_half_flat_m,
         "beyond eq. (1): half-width of the surface term's flat torso and pelvis, m "
         "(0 = capsules)");
  r->Add(p + "elbow_ring_along_share", &elbow_ring_along_share,
         "beyond eq. (1): share of an elbow ring's pull along its arm kept, 0 = the "
         "nearest point of the arm only (1 = paper)");
  r->Add(p + "bent_elbow_ring_weight", &bent_elbow_ring_weight,
         "beyond eq. (1): weight of a bent elbow's ring, times secondary_weight (1 = "
         "paper)");
  r->Add(p + "elbow_ring_min_bend_rad", &elbow_ring_min_bend_rad,
         "beyond eq. (1): elbow_ring_along_share and bent_elbow_ring_weight only for "
         "elbows bent more than this in the start posture, rad");
  r->Add(p + "head_on_sphere", &head_on_sphere,
         "beyond eq. (1): the head's extremum pulls the nearest point of the head's "
         "sphere, not its top (false = paper)");
  r->Add(p + "head_sphere_at_centre", &head_sphere_at_centre,
         "beyond eq. (1), with head_on_sphere: the sphere centred at the Head joint, "
         "its radius the joint's depth below the head's top");
  r->Add(
      p + "head_centroid_weight", &head_centroid_weight,
      "beyond eq. (1): with the MVS's labels, a pull of the Head joint onto the centroid "
      "of the points labelled head, across the head's axis, per unit of landmark "
      "metres (0 = paper)");
  r->Add(p + "head_centroid_min_points", &head_centroid_min_points,
         "head_centroid_weight's term only with at least this many points labelled head");
  r->Add(p + "toe_angle_deg", &toe_angle_deg,
         "beyond eq. (1): a foot's extremum pulls the point of the toe sphere this angle "
         "from the foot's axis toward its top, degrees (0 = paper, the toe tip)");
  r->Add(p + "wrist_straight_weight", &wrist_straight_weight,
         "beyond eq. (1): pull of each wrist toward straight (0 = paper)");
  r->Add(p + "wrist_straight_without_ring_only", &wrist_straight_without_ring_only,
         "beyond eq. (1): the wrist pull only on a wrist without its ring landmark");
  r->Add(p + "surface_weight", &surface_weight,
         "beyond eq. (1): pull of blob points outside every capsule on the capsule "
         "surface_rule picks (0 = paper)");
  r->Add(p + "surface_samples", &surface_samples,
         "beyond eq. (1): blob points the surface term samples");
  r->Add(p + "surface_rule", &surface_rule,
         "beyond eq. (1): the capsule an outside blob point pulls: axis (nearest axis) "
         "or surface (nearest surface)");
  r->Add(p + "surface_labels", &surface_labels,
         "beyond eq. (1): a surface sample the MVS labelled pulls its label's capsule "
         "(with surface_weight > 0 and the MVS on)");
  r->Add(p + "landmark_loss_m", &landmark_loss_m,
         "beyond eq. (1): Cauchy loss scale of the landmark residuals, m (0 = paper: "
         "squares)");
  r->Add(p + "joint_limits", &joint_limits, "elbows and knees bend one way only");
  r->Add(p + "length_prior_weight", &length_prior_weight,
         "initialisation: pull of the fitted length scales toward 1");
  r->Add(p + "min_length_scale", &min_length_scale,
         "initialisation: smallest fitted length scale");
  r->Add(p + "max_length_scale", &max_length_scale,
         "initialisation: largest fitted length scale");
}

const char* TerminationName(FitSummary::Termination t) {
  switch (t) {
    case FitSummary::Termination::kConverged:
      return "converged";
    case FitSummary::Termination::kNoConvergence:
      return "no_convergence";
    case FitSummary::Termination::kFailure:
      return "failure";
  }
  return "?";
}

std::string FitSummary::BriefReport() const {
  std::ostringstream s;
  s << "fit: " << TerminationName(termination) << ", " << iterations
    << " iterations, cost " << initial_cost << " -> " << final_cost << ", "
    << num_landmarks << " landmarks, " << num_intersecting_pairs << "/" << num_pairs
    << " capsule pairs intersecting";
  return s.str();
}

std::vector<double> FitResiduals(const BodyDimensions& dims,
                                 const std::vector<std::pair<int, int>>& pairs,
                                 const LandmarkTargets& targets,
                                 const FitOptions& options, const PostureParams& start,
                                 const PostureParams& q,
                                 const std::vector<Eigen::Vector3f>* surface,
                                 const std::vector<int>* surface_labels) {
  internal::PostureCost cost(dims, pairs, targets, options, start, surface,
                             surface_labels);
  std::vector<double> r(cost.num_residuals());
  cost(q.data(), r.data());
  return r;
}

FitSummary FitPosture(const BodyDimensions& dims,
                      const std::vector<std::pair<int, int>>& pairs,
                      const LandmarkTargets& targets, const FitOptions& options,
                      PostureParams* q, LengthScales* scales,
                      const std::vector<Eigen::Vector3f>* surface,
                      const std::vector<int>* surface_labels) {
  std::string why;
  if (!options.Check(&why)) throw OptionError("fit: " + why);
  FitSummary out;
  auto* functor = new internal::PostureCost(dims, pairs, targets, options, *q, surface,
                                            surface_labels);
  out.num_landmarks = static_cast<int>(functor->active.size());
  out.num_pairs = static_cast<int>(functor->pairs.size());
  const int num_residuals = functor->num_residuals();
  // The cost the problem owns (alive until it goes): its pairs are the
  // intersection term's (IntersectionTermPairs), counted again at the end.
  const internal::PostureCost* cost = functor;
  ceres::Problem problem;
  if (scales == nullptr) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<internal::PostureCost, ceres::DYNAMIC, kNumDof>(
            functor, num_residuals),
        nullptr, q->data());
  } else {
    auto* both =
        new internal::PostureAndLengthCost(*functor, options.length_prior_weight);
    delete functor;
    cost = &both->cost;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<internal::PostureAndLengthCost, ceres::DYNAMIC,
                                        kNumDof, kNumLengthScales>(both,
                                                                   both->num_residuals()),
        nullptr, q->data(), scales->data());
    for (int k = 0; k < kNumLengthScales; ++k) {
      (*scales)[k] =
          std::clamp((*scales)[k], options.min_length_scale, options.max_length_scale);
      problem.SetParameterLowerBound(scales->data(), k, options.min_length_scale);
      problem.SetParameterUpperBound(scales->data(), k, options.max_length_scale);
    }
  }
  if (options.joint_limits) {
    // Left elbow flexes with negative angles (forearm to the front), the right
    // one with positive; knees with positive (shank backwards). model.h frames.
    const double hyper = 0.15, flex = 2.7;
    problem.SetParameterLowerBound(q->data(), kDofLElbow, -flex);
    problem.SetParameterUpperBound(q->data(), kDofLElbow, hyper);
    problem.SetParameterLowerBound(q->data(), kDofRElbow, -hyper);
    problem.SetParameterUpperBound(q->data(), kDofRElbow, flex);
    for (int knee : {kDofLKnee, kDofRKnee}) {
      problem.SetParameterLowerBound(q->data(), knee, -hyper);
      problem.SetParameterUpperBound(q->data(), knee, flex);
    }
    for (int dof : {kDofLElbow, kDofRElbow, kDofLKnee, kDofRKnee}) {
      const double lo = problem.GetParameterLowerBound(q->data(), dof);
      const double hi = problem.GetParameterUpperBound(q->data(), dof);
      (*q)[dof] = std::clamp((*q)[dof], lo, hi);
    }
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 32 unknowns: J^T J is tiny
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.num_threads = 1;  // deterministic, and the pipeline parallelises over frames
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.message = summary.message;
  switch (summary.termination_type) {
    case ceres::CONVERGENCE:
      out.termination = FitSummary::Termination::kConverged;
      break;
    case ceres::NO_CONVERGENCE:
      out.termination = FitSummary::Termination::kNoConvergence;
      break;
    default:
      out.termination = FitSummary::Termination::kFailure;
      break;
  }
  bool finite = std::isfinite(out.final_cost);
  for (double v : *q) finite &= std::isfinite(v);
  if (scales)
    for (double v : *scales) finite &= std::isfinite(v);
  if (!finite) {
    out.termination = FitSummary::Termination::kFailure;
    out.message = "non-finite posture or cost";
  }
  const ModelPose pose =
      ForwardKinematics(scales ? ApplyLengthScales(dims, *scales) : dims, *q);
  for (const auto& [i, j] : cost->pairs) {
    const Capsule& a = pose.capsules[i - 1];
    const Capsule& b = pose.capsules[j - 1];
    // A micrometre of slack: the solver stops with touching capsules at c ~ 0.
    if (SegmentSegmentDistance(a.a, a.b, b.a, b.b) < a.radius + b.radius - 1e-6)
      ++out.num_intersecting_pairs;
  }
  return out;
}

}  // namespace mkpose
