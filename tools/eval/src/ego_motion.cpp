#include "velopose/eval/ego_motion.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Dense>

#include "velopose/estimator/check_field.h"

namespace velopose::eval {

namespace {

std::uint64_t CellKey(std::int64_t cx, std::int64_t cy) {
  return (static_cast<std::uint64_t>(cx + (1 << 30)) << 32) | static_cast<std::uint64_t>(cy + (1 << 30));
}

// The obstacle points within range and height, merged per xy cell (centroids), in cell order.
std::vector<Eigen::Vector2d> Prepare(const std::vector<Eigen::Vector3f>& points, const EgoMotionParams& p) {
  std::unordered_map<std::uint64_t, std::size_t> index;
  std::vector<Eigen::Vector3d> sums;  // x, y, count
  std::vector<std::uint64_t> keys;
  for (const Eigen::Vector3f& q : points) {
    if (!q.allFinite() || q.z() < p.min_z || q.z() > p.max_z) continue;
    const double x = q.x(), y = q.y();
    if (x * x + y * y > p.max_range * p.max_range) continue;
    const std::uint64_t key =
        CellKey(static_cast<std::int64_t>(std::floor(x / p.voxel)), static_cast<std::int64_t>(std::floor(y / p.voxel)));
    const auto [it, added] = index.try_emplace(key, sums.size());
    if (added) {
      sums.emplace_back(0.0, 0.0, 0.0);
      keys.push_back(key);
    }
    sums[it->second] += Eigen::Vector3d(x, y, 1.0);
  }
  std::vector<std::size_t> order(sums.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return keys[a] < keys[b]; });
  std::vector<Eigen::Vector2d> out;
  out.reserve(order.size());
  for (const std::size_t i : order) out.emplace_back(sums[i].x() / sums[i].z(), sums[i].y() / sums[i].z());
  return out;
}

// The previous scan's points in a hash grid of cell `cell`: the nearest within `cell` of a query
// is in its cell or the 8 around it.
class NearestGrid {
 public:
  NearestGrid(const std::vector<Eigen::Vector2d>& points, double cell) : points_(points), cell_(cell) {
    for (std::size_t i = 0; i < points.size(); ++i) cells_[Key(points[i])].push_back(i);
  }
  // The index of the nearest point within `within`, or -1.
  long Nearest(const Eigen::Vector2d& q, double within) const {
    const std::int64_t cx = static_cast<std::int64_t>(std::floor(q.x() / cell_));
    const std::int64_t cy = static_cast<std::int64_t>(std::floor(q.y() / cell_));
    long best = -1;
    double best_d2 = within * within;
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(CellKey(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (const std::size_t i : it->second) {
          const double d2 = (points_[i] - q).squaredNorm();
          if (d2 < best_d2 || (d2 == best_d2 && best >= 0 && static_cast<long>(i) < best)) {
            best_d2 = d2;
            best = static_cast<long>(i);
          }
        }
      }
    }
    return best;
  }
  // The indices of the points within `radius` (at most the cell size) of `q`, in index order.
  std::vector<std::size_t> Within(const Eigen::Vector2d& q, double radius) const {
    const std::int64_t cx = static_cast<std::int64_t>(std::floor(q.x() / cell_));
    const std::int64_t cy = static_cast<std::int64_t>(std::floor(q.y() / cell_));
    std::vector<std::size_t> out;
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(CellKey(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (const std::size_t i : it->second) {
          if ((points_[i] - q).squaredNorm() <= radius * radius) out.push_back(i);
        }
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  std::uint64_t Key(const Eigen::Vector2d& q) const {
    return CellKey(static_cast<std::int64_t>(std::floor(q.x() / cell_)), static_cast<std::int64_t>(std::floor(q.y() / cell_)));
  }
  const std::vector<Eigen::Vector2d>& points_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

bool EgoMotionParams::Validate(std::string* error) const {
  using estimator::CheckField;
  const std::string p = "EgoMotionParams::";
  return CheckField(std::isfinite(voxel) && voxel >= 0.01 && voxel <= 5, p + "voxel", "in [0.01, 5]", voxel, error) &&
         CheckField(std::isfinite(max_range) && max_range > 0 && max_range <= 1000, p + "max_range", "in (0, 1000]",
                    max_range, error) &&
         CheckField(std::isfinite(min_z) && std::abs(min_z) <= 100, p + "min_z", "in [-100, 100]", min_z, error) &&
         CheckField(std::isfinite(max_z) && max_z > min_z && max_z <= 100, p + "max_z", "in (min_z, 100]", max_z,
                    error) &&
         CheckField(std::isfinite(max_distance) && max_distance > 0 && max_distance <= 20, p + "max_distance",
                    "in (0, 20]", max_distance, error) &&
         CheckField(std::isfinite(final_distance) && final_distance > 0 && final_distance <= max_distance,
                    p + "final_distance", "in (0, max_distance]", final_distance, error) &&
         CheckField(iterations >= 1 && iterations <= 1000, p + "iterations", "in [1, 1000]", iterations, error) &&
         CheckField(min_inliers >= 3, p + "min_inliers", ">= 3", min_inliers, error);
}

namespace {

// Each target point's local structure from its neighbours within `radius`: on a line (a wall, a
// car's side) its unit normal, else none (a pole, a corner: matched point to point).
std::vector<Eigen::Vector2d> Normals(const std::vector<Eigen::Vector2d>& target, const NearestGrid& grid,
                                     double radius) {
  std::vector<Eigen::Vector2d> normals(target.size(), Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < target.size(); ++i) {
    const std::vector<std::size_t> near = grid.Within(target[i], radius);
    if (near.size() < 3) continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const std::size_t j : near) mean += target[j];
    mean /= static_cast<double>(near.size());
    double sxx = 0, sxy = 0, syy = 0;
    for (const std::size_t j : near) {
      const Eigen::Vector2d d = target[j] - mean;
      sxx += d.x() * d.x();
      sxy += d.x() * d.y();
      syy += d.y() * d.y();
    }
    // The 2x2 covariance's eigenvalues; a line when the smaller is under a tenth of the larger.
    const double half_trace = 0.5 * (sxx + syy), det = sxx * syy - sxy * sxy;
    const double root = std::sqrt(std::max(0.0, half_trace * half_trace - det));
    const double big = half_trace + root, small = half_trace - root;
    if (!(big > 0.0) || small > 0.1 * big) continue;
    // The eigenvector of the smaller eigenvalue.
    Eigen::Vector2d n = std::abs(sxy) > 1e-12 ? Eigen::Vector2d(sxy, small - sxx)
                        : (sxx < syy ? Eigen::Vector2d(1.0, 0.0) : Eigen::Vector2d(0.0, 1.0));
    normals[i] = n.normalized();
  }
  return normals;
}

}  // namespace

Registration RegisterScans(const std::vector<Eigen::Vector3f>& previous, const std::vector<Eigen::Vector3f>& current,
                           const estimator::Pose2& guess, const EgoMotionParams& p) {
  const std::vector<Eigen::Vector2d> target = Prepare(previous, p);
  const std::vector<Eigen::Vector2d> source = Prepare(current, p);
  const NearestGrid grid(target, p.max_distance);
  // Point to line where the target is a line (a wall gives no pull along itself), else point to
  // point: Gauss-Newton on the residuals, the rotation linearised about the moved points.
  const std::vector<Eigen::Vector2d> normals = Normals(target, grid, 2.0 * p.voxel);
  Registration r;
  r.motion = guess;
  for (int it = 0; it < p.iterations; ++it) {
    // The correspondence distance shrinks geometrically from max_distance to final_distance.
    const double f = p.iterations > 1 ? static_cast<double>(it) / (p.iterations - 1) : 1.0;
    const double within = p.max_distance * std::pow(p.final_distance / p.max_distance, f);
    const double c = std::cos(r.motion.yaw), s = std::sin(r.motion.yaw);
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    std::size_t pairs = 0;
    double sq = 0.0;
    const auto row = [&](const Eigen::Vector2d& n, const Eigen::Vector2d& m, double residual) {
      const Eigen::Vector3d j(n.x(), n.y(), n.x() * -m.y() + n.y() * m.x());
      jtj += j * j.transpose();
      jtr += j * residual;
    };
    for (const Eigen::Vector2d& q : source) {
      const Eigen::Vector2d m(r.motion.x + c * q.x() - s * q.y(), r.motion.y + s * q.x() + c * q.y());
      const long k = grid.Nearest(m, within);
      if (k < 0) continue;
      const Eigen::Vector2d& t = target[static_cast<std::size_t>(k)];
      const Eigen::Vector2d& n = normals[static_cast<std::size_t>(k)];
      ++pairs;
      if (n.squaredNorm() > 0.0) {
        const double d = n.dot(m - t);
        row(n, m, d);
        sq += d * d;
      } else {
        row({1.0, 0.0}, m, m.x() - t.x());
        row({0.0, 1.0}, m, m.y() - t.y());
        sq += (m - t).squaredNorm();
      }
    }
    r.inliers = pairs;
    if (static_cast<int>(pairs) < p.min_inliers) {
      r.motion = guess;
      r.converged = false;
      r.rms = 0.0;
      return r;
    }
    r.rms = std::sqrt(sq / static_cast<double>(pairs));
    // A small damping keeps a scene that constrains one direction weakly from jumping along it.
    const Eigen::Vector3d delta = -(jtj + 1e-6 * jtj.trace() * Eigen::Matrix3d::Identity()).ldlt().solve(jtr);
    const double dyaw = delta.z(), cd = std::cos(dyaw), sd = std::sin(dyaw);
    // The update x' = R_d x + t applied after the current motion.
    const estimator::Pose2 before = r.motion;
    r.motion = {cd * before.x - sd * before.y + delta.x(), sd * before.x + cd * before.y + delta.y(),
                estimator::WrapPi(before.yaw + dyaw)};
  }
  r.converged = true;
  return r;
}

EgoMotion::EgoMotion(const EgoMotionParams& params) : params_(params) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
}

estimator::Pose2 EgoMotion::Add(const std::vector<Eigen::Vector3f>& obstacles) {
  if (poses_.empty()) {
    poses_.push_back({0.0, 0.0, 0.0});
  } else {
    const estimator::Pose2 guess = registrations_.empty() ? estimator::Pose2{0.0, 0.0, 0.0} : registrations_.back().motion;
    const Registration r = RegisterScans(previous_, obstacles, guess, params_);
    registrations_.push_back(r);
    poses_.push_back(estimator::Compose(poses_.back(), r.motion));
  }
  previous_ = obstacles;
  return poses_.back();
}

}  // namespace velopose::eval
