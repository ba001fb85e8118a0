#include "velopose/estimator/sized_lfm_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "size_evidence.h"

namespace velopose::estimator {

namespace {

// The classes the height evidence admits, in increasing area; when it admits none, the tallest
// class for a vehicle taller than every class, else the lowest.
std::vector<std::size_t> CandidateClasses(const std::vector<SizeClass>& classes, const HeightEvidence& height) {
  std::size_t tallest = 0;
  for (std::size_t k = 0; k < classes.size(); ++k) {
    if (classes[k].max_height > classes[tallest].max_height) tallest = k;
  }
  std::vector<std::size_t> candidates;
  for (std::size_t k = 0; k < classes.size(); ++k) {
    if (classes[k].max_height < height.low || classes[k].min_height > height.high) continue;
    if (classes[k].needs_height && !std::isfinite(height.low)) continue;
    candidates.push_back(k);
  }
  if (candidates.empty()) {
    std::size_t lowest = 0;
    for (std::size_t k = 0; k < classes.size(); ++k) {
      if (classes[k].min_height < classes[lowest].min_height) lowest = k;
    }
    candidates.push_back(height.low > classes[tallest].max_height ? tallest : lowest);
  }
  return candidates;
}

// Each candidate class's search without the flip check, and its mean score per point.
struct ClassSearch {
  std::vector<std::size_t> index;  // into the classes, as the candidates
  std::vector<ScalingSeriesResult> searches;  // Algorithm 1's answer, before the checks
  std::vector<Rng> after;                     // the generator as the search left it
  std::vector<PoseEstimate> estimates;        // with the see-through check
  std::vector<double> mean_score;
  double best = -std::numeric_limits<double>::infinity();  // the highest mean score
  std::size_t evaluated = 0;                                // poses scored by all the searches
};

// Every class searches from the same generator state `start`: the choice does not depend on
// the order. With `shared` > 0 the first `shared` relaxed iterations run once, with the model
// of the middle candidate (by area), and each class goes on from their neighbourhoods, moved so
// that the visible sides stay where they are.
ClassSearch SearchClasses(const std::vector<SizeClass>& classes,
                          const std::vector<std::unique_ptr<LikelihoodFieldEstimator>>& per_class,
                          const std::vector<std::size_t>& candidates, const Cluster& cluster,
                          const ScanContext& scan, const PreparedPoints& points, const Rng& start, int shared) {
  ClassSearch s;
  const std::size_t mid = candidates[(candidates.size() - 1) / 2];
  std::optional<ScalingSeriesRun> common;
  Rng common_rng = start;
  if (shared > 0) {
    common = per_class[mid]->StartSearch(points);
    const PoseScorer score = per_class[mid]->ScorerOf(cluster, points);
    for (int i = 0; i < shared && !common->relaxed_done(); ++i) common->Step(score, common_rng);
  }
  const std::size_t common_poses = common ? common->poses_evaluated() : 0;
  s.evaluated = common_poses;
  for (const std::size_t k : candidates) {
    const LikelihoodFieldEstimator& est = *per_class[k];
    Rng r = common_rng;
    ScalingSeriesRun run = common ? *common : est.StartSearch(points);
    if (common && k != mid) {
      // The visible sides stay where the middle class's box has them: a longer or wider class
      // grows away from the sensor.
      const SizeClass &from = classes[mid], &to = classes[k];
      run.MoveCentres([&](const Pose2& p) {
        return MovedFromTheSidesSeen(p, cluster.sensor_origin, from.length, from.width, 0.5 * (to.length - from.length),
                                     0.5 * (to.width - from.width));
      });
    }
    const PoseScorer score = est.ScorerOf(cluster, points);
    while (!run.relaxed_done()) run.Step(score, r);
    ScalingSeriesResult first = run.Finish(score, r);
    PoseEstimate e = est.Finish(cluster, scan, points, first, first.poses_evaluated - common_poses, 0u);
    s.evaluated += e.poses_evaluated;
    s.searches.push_back(std::move(first));
    s.after.push_back(r);
    // Eq. 2's sum per point without alpha (which depends on the class's area); weights average 1.
    const double m = e.score / (est.alpha() * static_cast<double>(std::max<std::size_t>(1, points.points.size())));
    s.best = std::max(s.best, m);
    s.mean_score.push_back(m);
    s.estimates.push_back(std::move(e));
    s.index.push_back(k);
  }
  return s;
}

// Among the classes that explain the points (mean score within `margin` of the best), the one
// of highest P(height evidence | class) / area (params.h, SizeClassParams); on a tie the first,
// the smallest. Returns the position in `s`.
std::size_t ChooseClass(const std::vector<SizeClass>& classes, const ClassSearch& s, const HeightEvidence& height,
                        double margin) {
  std::size_t k = 0;
  double best_weight = -1.0;
  for (std::size_t i = 0; i < s.index.size(); ++i) {
    if (s.mean_score[i] < s.best - margin) continue;
    const SizeClass& c = classes[s.index[i]];
    const double weight = ShareWithin(c, height) / (c.length * c.width);
    if (weight > best_weight) {
      best_weight = weight;
      k = i;
    }
  }
  return k;
}

}  // namespace

SizedLikelihoodFieldEstimator::SizedLikelihoodFieldEstimator(const EstimatorParams& params) : params_(params) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
  classes_ = params_.size_classes.classes;
  std::stable_sort(classes_.begin(), classes_.end(),
                   [](const SizeClass& a, const SizeClass& b) { return a.length * a.width < b.length * b.width; });
  for (const SizeClass& c : classes_) {
    EstimatorParams p = params_;
    p.model.length = c.length;
    p.model.width = c.width;
    p.model.visible_band = std::min(p.model.visible_band, c.width);
    p.model.raked_front = c.raked_front;
    per_class_.push_back(std::make_unique<LikelihoodFieldEstimator>(p));
  }
}

std::optional<PointRule> SizedLikelihoodFieldEstimator::point_rule() const { return LikelihoodFieldPointRule(params_); }

PoseEstimate SizedLikelihoodFieldEstimator::EstimateFromPoints(const Cluster& cluster, const ScanContext& scan,
                                                               const PreparedPoints& points, Rng& rng) const {
  const Rng start = rng;
  const HeightEvidence height = HeightEvidenceOf(cluster, scan.range_image.get(), params_.size_classes, params_.max_abs_coordinate);
  const std::vector<std::size_t> candidates = CandidateClasses(classes_, height);
  const ClassSearch search = SearchClasses(classes_, per_class_, candidates, cluster, scan, points, start,
                                           params_.size_classes.shared_iterations);
  rng = start;
  rng.discard(1);  // the caller's generator moves on, as with any other method
  const std::size_t k = ChooseClass(classes_, search, height, params_.size_classes.margin);
  const std::size_t kept = search.index[k];
  PoseEstimate e = search.estimates[k];
  std::size_t evaluated = search.evaluated;
  if (params_.flip_check.enabled) {
    // The flip check once, for the class kept, on its search's answer: where it keeps that
    // answer, the estimate stands as the class's search gave it.
    const LikelihoodFieldEstimator& est = *per_class_[kept];
    ScalingSeriesResult r = search.searches[k];
    Rng after = search.after[k];
    bool turned = false;
    std::size_t flip_evaluated = 0;
    if (est.FlipCheck(cluster, scan, points, after, &r, &turned, &flip_evaluated)) {
      evaluated += flip_evaluated;
      if (turned) {
        const PoseEstimate f = est.Finish(cluster, scan, points, r, 0, 0u);
        evaluated += f.poses_evaluated;
        e.pose = f.pose;
        e.score = f.score;
      }
      e.checks |= kFlipCheck;
    }
  }
  e.poses_evaluated = evaluated;
  if (height.ray_above) e.checks |= kRayAboveHeight;
  e.has_size = true;
  e.length = classes_[kept].length;
  e.width = classes_[kept].width;
  return e;
}

}  // namespace velopose::estimator
