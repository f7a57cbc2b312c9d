#include "ferro/tasks/route_planner.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "ferro/tasks/clearance.hpp"

namespace ferro::tasks {
namespace {

constexpr int kMaxCells = 1000000;
constexpr float kUnvisited = std::numeric_limits<float>::infinity();
constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();
/// A cell closer than the clearance asked costs up to this many times more to cross: any way
/// round that keeps the clearance is taken first.
constexpr float kSqueezeCost = 1000.0f;

}  // namespace

RoutePlanner::RoutePlanner(double usable_radius_m, const RoutePlannerSettings& settings,
                           const std::optional<ViewRectangle>& usable_view)
    : usable_radius_m_(usable_radius_m), usable_view_(usable_view), cell_m_(settings.cell_m) {
  if (!(usable_radius_m > 0.0) || !(settings.cell_m > 0.0) || !std::isfinite(usable_radius_m)) {
    throw std::invalid_argument("RoutePlanner: the usable radius and the cell must be > 0");
  }
  const double side = std::ceil(2.0 * usable_radius_m / settings.cell_m) + 1.0;
  if (side * side > kMaxCells) throw std::invalid_argument("RoutePlanner: more than a million cells");
  side_ = static_cast<int>(side);
  const std::size_t cells = static_cast<std::size_t>(side_) * static_cast<std::size_t>(side_);
  clearance_.resize(cells);
  cost_.resize(cells);
  parent_.resize(cells);
  open_.reserve(cells);
}

int RoutePlanner::cellOf(const Vec2& p) const {
  const auto index = [&](double x) {
    return std::clamp(static_cast<int>(std::lround((x + usable_radius_m_) / cell_m_)), 0, side_ - 1);
  };
  return index(p.y()) * side_ + index(p.x());
}

Vec2 RoutePlanner::centreOf(int cell) const {
  return Vec2((cell % side_) * cell_m_ - usable_radius_m_, (cell / side_) * cell_m_ - usable_radius_m_);
}

double RoutePlanner::insideDistance(const Vec2& p) const {
  const double in_dish = usable_radius_m_ - p.norm();
  return usable_view_ ? std::min(in_dish, usable_view_->insideDistance(p)) : in_dish;
}

double RoutePlanner::clearanceAt(const Vec2& p, double radius_m, const std::vector<Obstacle>& bodies) const {
  return std::min(insideDistance(p), sweptGap(p, p, radius_m, bodies));
}

double RoutePlanner::legClearance(const Vec2& a, const Vec2& b, double radius_m,
                                  const std::vector<Obstacle>& bodies) const {
  return std::min({insideDistance(a), insideDistance(b), sweptGap(a, b, radius_m, bodies)});
}

std::optional<std::vector<Vec2>> RoutePlanner::plan(const Vec2& from, const Vec2& to, double radius_m,
                                                    double clearance_m, const std::vector<Obstacle>& bodies) {
  if (clearanceAt(to, radius_m, bodies) < clearance_m) return std::nullopt;
  // A start closer than asked may be left only by legs that get no closer than it already is.
  const double start_clearance = std::min(clearance_m, clearanceAt(from, radius_m, bodies));
  if (legClearance(from, to, radius_m, bodies) >= start_clearance && start_clearance >= clearance_m) {
    return std::vector<Vec2>{from, to};
  }
  const int start = cellOf(from);
  const int goal = cellOf(to);
  // Clearances are computed for the cells the search reaches, not the whole grid.
  std::fill(clearance_.begin(), clearance_.end(), kUnknown);
  const auto clearanceOf = [&](int cell) {
    float& c = clearance_[static_cast<size_t>(cell)];
    if (std::isnan(c)) c = static_cast<float>(clearanceAt(centreOf(cell), radius_m, bodies));
    return c;
  };
  std::fill(cost_.begin(), cost_.end(), kUnvisited);
  open_.clear();
  const auto heuristic = [&](int cell) { return static_cast<float>((centreOf(cell) - centreOf(goal)).norm()); };
  const auto later = [](const std::pair<float, int>& a, const std::pair<float, int>& b) { return a.first > b.first; };
  cost_[static_cast<size_t>(start)] = 0.0f;
  parent_[static_cast<size_t>(start)] = -1;
  open_.push_back({heuristic(start), start});
  const float wanted = static_cast<float>(clearance_m);
  bool found = false;
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(), later);
    const auto [estimate, cell] = open_.back();
    open_.pop_back();
    const float g = cost_[static_cast<size_t>(cell)];
    if (estimate - heuristic(cell) > g + 1e-9f) continue;  // a stale entry
    if (cell == goal) {
      found = true;
      break;
    }
    const int x = cell % side_, y = cell / side_;
    const float here = clearanceOf(cell);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || x + dx < 0 || x + dx >= side_ || y + dy < 0 || y + dy >= side_) continue;
        const int next = cell + dy * side_ + dx;
        const float there = clearanceOf(next);
        // Into a body only to get out of it; closer than asked only at a price that grows with
        // how much closer (a droplet between objects has no way that keeps the clearance).
        if (there < 0.0f && there < here) continue;
        const float squeeze = there < wanted ? 1.0f + kSqueezeCost * (wanted - there) / wanted : 1.0f;
        const float step = squeeze * static_cast<float>(cell_m_ * ((dx != 0 && dy != 0) ? M_SQRT2 : 1.0));
        if (g + step < cost_[static_cast<size_t>(next)]) {
          cost_[static_cast<size_t>(next)] = g + step;
          parent_[static_cast<size_t>(next)] = cell;
          open_.push_back({g + step + heuristic(next), next});
          std::push_heap(open_.begin(), open_.end(), later);
        }
      }
    }
  }
  if (!found) return std::nullopt;
  std::vector<Vec2> cells;
  for (int c = goal; c != -1; c = parent_[static_cast<size_t>(c)]) cells.push_back(centreOf(c));
  std::reverse(cells.begin(), cells.end());
  cells.front() = from;
  cells.back() = to;
  // The longest straight legs that stay as clear as the grid's path: from each point, the
  // farthest later point reached in a straight line.
  std::vector<Vec2> route{from};
  std::size_t at = 0;
  while (at + 1 < cells.size()) {
    const double needed = at == 0 ? start_clearance : clearance_m;
    std::size_t reach = at + 1;
    for (std::size_t j = cells.size() - 1; j > at + 1; --j) {
      if (legClearance(cells[at], cells[j], radius_m, bodies) >= needed) {
        reach = j;
        break;
      }
    }
    route.push_back(cells[reach]);
    at = reach;
  }
  return route;
}

}  // namespace ferro::tasks
