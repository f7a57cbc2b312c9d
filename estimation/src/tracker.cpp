#include "ferro/estimation/tracker.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <fmt/format.h>

#include "ferro/estimation/ellipse_fit.hpp"

namespace ferro::estimation {
namespace {

/// More blobs than this in one region are noise or clutter; the tracker wants the largest.
constexpr int kMaxBlobs = 64;
constexpr double kFullScale = 255.0;
/// Smallest region worth measuring, in background bands: the band must leave an inside.
constexpr int kMinRegionBands = 4;
/// Step of the finite differences of the lens's Jacobian [px]: the lens bends over hundreds of
/// pixels, so its Jacobian is quadratic to far below rounding over one.
constexpr double kLensDerivativeStepPx = 1.0;

struct Moments {
  double mass = 0.0;
  /// Weighted mean, relative to the blob's centroid, in region pixels.
  Vec2 offset = Vec2::Zero();
  Mat2 covariance = Mat2::Zero();
};

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("TrackerSettings: " + what);
}

const TrackerSettings& validated(const TrackerSettings& s) {
  require(s.mask_margin_px >= 0 && s.border_margin_px >= 0, "margins must be >= 0");
  require(s.background_band_px >= 1 && s.background_refits >= 0, "background_band_px >= 1, background_refits >= 0");
  require(s.core_depth_px >= 1, "core_depth_px must be >= 1");
  require(s.white_droplet_exclusion_px >= 0.0, "white_droplet_exclusion_px must be >= 0");
  require(s.acquisition_block_px >= 1 && s.acquisition_fit_step >= 1,
          "acquisition_block_px and _fit_step must be >= 1");
  require(s.colour_threshold > 0.0 && s.colour_threshold < 1.0, "colour_threshold must lie in (0, 1)");
  require(s.white_contrast_threshold > 0.0 && s.white_contrast_threshold < 1.0,
          "white_contrast_threshold must lie in (0, 1)");
  require(s.droplet_colour_exclusion > 0.0 && s.droplet_colour_exclusion < 1.0,
          "droplet_colour_exclusion must lie in (0, 1)");
  return s;
}

/// The rig parser refuses these with the file and key; a rig built in code is checked here.
const TrackerThresholds& validated(const TrackerThresholds& t) {
  const auto fraction = [](double v) { return v > 0.0 && v < 1.0; };
  require(fraction(t.droplet_contrast_threshold), "droplet_contrast_threshold must lie in (0, 1)");
  require(fraction(t.ball_threshold), "ball_threshold must lie in (0, 1)");
  require(fraction(t.background_outlier_fraction), "background_outlier_fraction must lie in (0, 1)");
  require(fraction(t.min_area_fraction) && t.max_area_fraction > 1.0,
          "expected 0 < min_area_fraction < 1 < max_area_fraction");
  require(t.blur_sigma_px >= 0.0, "blur_sigma_px must be >= 0");
  require(t.droplet_search_margin_m >= 0.0 && t.ball_search_margin_m >= 0.0, "search margins must be >= 0");
  return t;
}

/// The ball's channel is compared with this one: the floor and the droplet are grey, so the
/// difference is zero on both and large on a ball of that colour.
int referenceChannel(TrackerThresholds::Channel ball) {
  return ball == TrackerThresholds::Channel::kRed     ? static_cast<int>(TrackerThresholds::Channel::kGreen)
         : ball == TrackerThresholds::Channel::kGreen ? static_cast<int>(TrackerThresholds::Channel::kRed)
                                                      : static_cast<int>(TrackerThresholds::Channel::kGreen);
}

/// Colour slots of the block-mean scores: the five object colours and the rig's ball.
constexpr int kScoreSlots = 6;
constexpr int kRigBallSlot = 5;

/// The slot of an object's block-mean scores.
int scoreSlot(bool rig_ball, ObjectColour colour) { return rig_ball ? kRigBallSlot : static_cast<int>(colour); }

/// An object colour's score of one BGR pixel in grey levels: zero or below on the grey floor
/// and the black droplet. White's is its darkest channel, weighed against a background later.
int colourScore(ObjectColour colour, const unsigned char* bgr) {
  const int b = bgr[0], g = bgr[1], r = bgr[2];
  switch (colour) {
    case ObjectColour::kRed:
      return r - g;
    case ObjectColour::kGreen:
      return g - std::max(r, b);
    case ObjectColour::kBlue:
      return b - std::max(r, g);
    case ObjectColour::kYellow:
      return std::min(r, g) - b;
    case ObjectColour::kWhite:
      return std::min(b, std::min(g, r));
  }
  return r - g;
}

/// Adds to each block's entry of `sums` the block's sum of `score` over one row of its pixels.
template <typename Score>
void addBlockSums(const unsigned char* bgr, int blocks, int block_px, float* sums, Score score) {
  for (int bx = 0; bx < blocks; ++bx, bgr += 3 * block_px) {
    int sum = 0;
    for (int j = 0; j < block_px; ++j) sum += score(bgr + 3 * j);
    sums[bx] += static_cast<float>(sum);
  }
}

/// addBlockSums of one colour's score, the colour fixed for the whole row.
void addColourBlockSums(ObjectColour colour, const unsigned char* bgr, int blocks, int block_px, float* sums) {
  const auto of = [&](auto fixed) {
    addBlockSums(bgr, blocks, block_px, sums,
                 [](const unsigned char* px) { return colourScore(decltype(fixed)::value, px); });
  };
  switch (colour) {
    case ObjectColour::kRed:
      return of(std::integral_constant<ObjectColour, ObjectColour::kRed>{});
    case ObjectColour::kGreen:
      return of(std::integral_constant<ObjectColour, ObjectColour::kGreen>{});
    case ObjectColour::kBlue:
      return of(std::integral_constant<ObjectColour, ObjectColour::kBlue>{});
    case ObjectColour::kYellow:
      return of(std::integral_constant<ObjectColour, ObjectColour::kYellow>{});
    case ObjectColour::kWhite:
      return of(std::integral_constant<ObjectColour, ObjectColour::kWhite>{});
  }
}

/// How far the brightest other channel outshines the droplet's: an object dark in it.
int tint(const unsigned char* bgr, int droplet_channel) {
  int other = 0;
  for (int c = 0; c < 3; ++c) {
    if (c != droplet_channel) other = std::max(other, static_cast<int>(bgr[c]));
  }
  return other - bgr[droplet_channel];
}

/// An object of this colour is dark in BGR channel c (green and blue in red, say): in that
/// channel it would look like the droplet.
bool darkIn(ObjectColour colour, int c) {
  switch (colour) {
    case ObjectColour::kRed:
      return c != 2;
    case ObjectColour::kGreen:
      return c != 1;
    case ObjectColour::kBlue:
      return c != 0;
    case ObjectColour::kYellow:
      return c == 0;
    case ObjectColour::kWhite:
      return false;
  }
  return false;
}

double largestObjectRadiusM(const Rig& rig, const Scene& scene) {
  double diameter = rig.ball.diameter_m;
  for (const SceneObject& object : scene.objects) diameter = std::max(diameter, object.diameter_m);
  return 0.5 * diameter;
}

/// Half the side of a search region [px]: the object's reach plus the search margin, and at
/// least enough for a background band on each side with an inside between them.
int regionHalfPx(double reach_m, double margin_m, double m_per_px, const TrackerSettings& s) {
  const int wanted = static_cast<int>(std::ceil((reach_m + margin_m) / m_per_px));
  return std::max(wanted, kMinRegionBands * s.background_band_px);
}

/// Aspect ratio and long axis of a blob from its second moments: an ellipse with semi-axes
/// a, b has eigenvalues a²/4 and b²/4.
void shapeFromCovariance(const Mat2& covariance, double& sigma, Vec2& axis) {
  const Eigen::SelfAdjointEigenSolver<Mat2> eigen(covariance);
  const double small = std::max(eigen.eigenvalues()(0), 1e-12);
  sigma = std::sqrt(std::max(eigen.eigenvalues()(1), small) / small);
  axis = eigen.eigenvectors().col(1);
}

/// Moments of `weights` over the non-zero pixels of `mask` within `box`, about the blob's centroid.
Moments weightedMoments(const cv::Mat& weights, const cv::Mat& mask, const cv::Rect& box, const Blob& blob) {
  double m0 = 0.0, mx = 0.0, my = 0.0, mxx = 0.0, mxy = 0.0, myy = 0.0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const float* w = weights.ptr<float>(y);
    const unsigned char* in = mask.ptr<unsigned char>(y);
    const double dy = y - blob.cy;
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (!in[x]) continue;
      const double dx = x - blob.cx;
      const double v = w[x];
      m0 += v;
      mx += v * dx;
      my += v * dy;
      mxx += v * dx * dx;
      mxy += v * dx * dy;
      myy += v * dy * dy;
    }
  }
  Moments m;
  m.mass = m0;
  if (!(m0 > 0.0)) return m;
  m.offset = Vec2(mx / m0, my / m0);
  m.covariance << mxx / m0 - m.offset.x() * m.offset.x(), mxy / m0 - m.offset.x() * m.offset.y(),
      mxy / m0 - m.offset.x() * m.offset.y(), myy / m0 - m.offset.y() * m.offset.y();
  return m;
}

/// Mean weight over the blob's pixels that have blob pixels `depth` away in all four directions:
/// the fully covered inside, untouched by the anti-aliased edge. 0 when there are none.
double coreMean(const cv::Mat& weights, const cv::Mat& labels, const Blob& blob, int depth) {
  double sum = 0.0;
  int count = 0;
  for (int y = blob.y0 + depth; y <= blob.y1 - depth; ++y) {
    const int* up = labels.ptr<int>(y - depth);
    const int* here = labels.ptr<int>(y);
    const int* down = labels.ptr<int>(y + depth);
    const float* w = weights.ptr<float>(y);
    for (int x = blob.x0 + depth; x <= blob.x1 - depth; ++x) {
      const int l = blob.label;
      if (here[x] == l && here[x - depth] == l && here[x + depth] == l && up[x] == l && down[x] == l) {
        sum += w[x];
        ++count;
      }
    }
  }
  return count > 0 ? sum / count : 0.0;
}

/// Buffers for the largest region or the full-frame search's block image, whichever is larger.
cv::Size bufferSize(const Rig& rig, const TrackerSettings& s, int largest_region_half_px) {
  const int side = 2 * largest_region_half_px + 1;
  return cv::Size(std::max(side, rig.camera.width_px / s.acquisition_block_px),
                  std::max(side, rig.camera.height_px / s.acquisition_block_px));
}

}  // namespace

Tracker::Tracker(const Rig& rig, const TrackerSettings& settings, const Scene& scene)
    : settings_(validated(settings)),
      thresholds_(validated(rig.tracker)),
      camera_(rig.camera),
      droplet_roi_half_px_(regionHalfPx(rig.longestDropletSemiAxisM(), thresholds_.droplet_search_margin_m,
                                        camera_.metresPerPixel(), settings_)),
      ball_roi_half_px_(regionHalfPx(0.5 * rig.ball.diameter_m, thresholds_.ball_search_margin_m,
                                     camera_.metresPerPixel(), settings_)),
      droplet_channel_(static_cast<int>(thresholds_.droplet_channel)),
      ball_channel_(static_cast<int>(thresholds_.ball_colour)),
      ball_reference_channel_(referenceChannel(thresholds_.ball_colour)),
      droplet_area_px_(M_PI * std::pow(rig.droplet.footprint_radius_m / camera_.metresPerPixel(), 2)),
      coarse_droplet_area_(droplet_area_px_ / (settings.acquisition_block_px * settings.acquisition_block_px)),
      blobs_(bufferSize(rig, settings,
                        std::max({droplet_roi_half_px_, ball_roi_half_px_,
                                  regionHalfPx(largestObjectRadiusM(rig, scene), thresholds_.ball_search_margin_m,
                                               camera_.metresPerPixel(), settings_)}))
                 .height,
             bufferSize(rig, settings,
                        std::max({droplet_roi_half_px_, ball_roi_half_px_,
                                  regionHalfPx(largestObjectRadiusM(rig, scene), thresholds_.ball_search_margin_m,
                                               camera_.metresPerPixel(), settings_)}))
                 .width,
             kMaxBlobs) {
  if (scene.objects.size() > static_cast<std::size_t>(kMaxObjects)) {
    throw std::invalid_argument("Tracker: the scene holds more than kMaxObjects objects");
  }
  const cv::Size buffer =
      bufferSize(rig, settings_,
                 std::max({droplet_roi_half_px_, ball_roi_half_px_,
                           regionHalfPx(largestObjectRadiusM(rig, scene), thresholds_.ball_search_margin_m,
                                        camera_.metresPerPixel(), settings_)}));
  // Without a scene, the one ball of the rig.
  const Scene& looked_for = scene.objects.empty() ? oneBallScene(rig) : scene;
  report_objects_ = !scene.objects.empty();
  object_count_ = static_cast<int>(looked_for.objects.size());
  for (int i = 0; i < object_count_; ++i) {
    const SceneObject& object = looked_for.objects[static_cast<std::size_t>(i)];
    TrackedObject& o = objects_[static_cast<std::size_t>(i)];
    o.colour = object.colour;
    o.rig_ball = !report_objects_;
    o.radius_px = 0.5 * object.diameter_m / camera_.metresPerPixel();
    o.area_px = M_PI * std::pow(o.radius_px, 2);
    o.roi_half_px =
        regionHalfPx(0.5 * object.diameter_m, thresholds_.ball_search_margin_m, camera_.metresPerPixel(), settings_);
    exclude_coloured_ = exclude_coloured_ || (report_objects_ && darkIn(object.colour, droplet_channel_));
  }
  const int rows = buffer.height;
  const int cols = buffer.width;
  const int coarse_rows = camera_.height() / settings_.acquisition_block_px;
  const int coarse_cols = camera_.width() / settings_.acquisition_block_px;
  channel_buffer_.create(rows, cols, CV_32F);
  contrast_buffer_.create(rows, cols, CV_32F);
  binary_buffer_.create(rows, cols, CV_8U);
  grown_buffer_.create(rows, cols, CV_8U);
  spread_buffer_.create(rows, cols, CV_8U);
  coarse_red_.create(coarse_rows, coarse_cols, CV_32F);
  coarse_tint_.create(coarse_rows, coarse_cols, CV_32F);
  for (int i = 0; i < object_count_; ++i) {
    const TrackedObject& o = objects_[static_cast<std::size_t>(i)];
    cv::Mat& slot = coarse_scores_[static_cast<std::size_t>(scoreSlot(o.rig_ball, o.colour))];
    if (slot.empty()) slot.create(coarse_rows, coarse_cols, CV_32F);
  }
  // Each row and each column of a region crosses a convex blob's edge twice; a few more
  // crossings where noise wobbles about the half level.
  edge_points_.resize(static_cast<std::size_t>(4 * (rows + cols)));
}

void Tracker::reset() {
  has_droplet_ = false;
  for (TrackedObject& o : objects_) o.known = false;
}

void Tracker::expectObjectAt(int k, const Vec2& position_m) {
  if (k < 0 || k >= object_count_) throw std::invalid_argument("Tracker::expectObjectAt: no such object");
  objects_[static_cast<std::size_t>(k)].px = camera_.toPixel(position_m);
}

const Observation& Tracker::track(const cv::Mat& frame, double t_s) {
  if (frame.type() != CV_8UC3 || frame.cols != camera_.width() || frame.rows != camera_.height()) {
    throw std::invalid_argument(fmt::format("Tracker::track: expected a {}x{} 8-bit BGR frame, got {}x{} of type {}",
                                            camera_.width(), camera_.height(), frame.cols, frame.rows, frame.type()));
  }
  coarse_ready_ = false;
  observation_ = Observation{};
  observation_.t_s = t_s;

  BlobMeasurement droplet;
  has_droplet_ = findDroplet(frame, droplet_px_, droplet);
  if (has_droplet_) {
    droplet_px_ = droplet.centre_px;
    droplet_axis_px_ = droplet.axis_px;
    const double radius_px = std::sqrt(droplet.area_ratio * droplet_area_px_ / M_PI);
    droplet_a_px_ = radius_px * std::sqrt(droplet.sigma);
    droplet_b_px_ = radius_px / std::sqrt(droplet.sigma);
    observation_.lost = false;
    observation_.confidence = std::min(droplet.area_ratio, 1.0 / droplet.area_ratio);
    observation_.droplet_position = camera_.idealToWorld(droplet.ideal_centre_px);
    observation_.droplet_sigma = droplet.sigma;
    observation_.droplet_axis = camera_.toWorldDirection(droplet.axis_px).normalized();
  }

  for (int k = 0; k < object_count_; ++k) {
    TrackedObject& o = objects_[static_cast<std::size_t>(k)];
    BlobMeasurement seen;
    o.known = findObject(frame, k, o.px, seen);
    if (o.known) o.px = seen.centre_px;
    const Vec2 world = o.known ? camera_.idealToWorld(seen.ideal_centre_px) : Vec2::Zero();
    if (report_objects_) {
      ObjectObservation& out = observation_.objects[static_cast<std::size_t>(k)];
      out.found = o.known;
      out.position = world;
    }
    if (k == 0 && o.known) {
      observation_.ball_found = true;
      observation_.ball_position = world;
    }
  }
  observation_.object_count = report_objects_ ? object_count_ : 0;
  return observation_;
}

bool Tracker::findDroplet(const cv::Mat& frame, Vec2 guess_px, BlobMeasurement& out) {
  for (int pass = has_droplet_ ? 0 : 1; pass < 2; ++pass) {
    if (pass == 1) {
      prepareCoarse(frame);
      if (!acquireDroplet(guess_px)) return false;
    }
    // A blob the region cut is measured once more in a region centred on it.
    if (measureDroplet(frame, guess_px, out) && (!out.cut_by_region || measureDroplet(frame, out.centre_px, out))) {
      return true;
    }
  }
  return false;
}

bool Tracker::findObject(const cv::Mat& frame, int k, Vec2 guess_px, BlobMeasurement& out) {
  for (int pass = objects_[static_cast<std::size_t>(k)].known ? 0 : 1; pass < 2; ++pass) {
    if (pass == 1) {
      prepareCoarse(frame);
      if (!acquireObject(k, guess_px)) return false;
    }
    if (measureObject(frame, k, guess_px, out) && (!out.cut_by_region || measureObject(frame, k, out.centre_px, out))) {
      return true;
    }
  }
  return false;
}

int Tracker::score(const TrackedObject& o, const unsigned char* bgr) const {
  return o.rig_ball ? bgr[ball_channel_] - bgr[ball_reference_channel_] : colourScore(o.colour, bgr);
}

double Tracker::threshold(const TrackedObject& o) const {
  return o.rig_ball || o.colour == ObjectColour::kRed ? thresholds_.ball_threshold
         : o.colour == ObjectColour::kWhite           ? settings_.white_contrast_threshold
                                                      : settings_.colour_threshold;
}

cv::Rect Tracker::regionAround(const Vec2& p, int half) const {
  const int cx = static_cast<int>(std::lround(p.x()));
  const int cy = static_cast<int>(std::lround(p.y()));
  const cv::Rect square(cx - half, cy - half, 2 * half + 1, 2 * half + 1);
  return square & cv::Rect(0, 0, camera_.width(), camera_.height());
}

int Tracker::pickBlob(double expected_area) const {
  int best = -1;
  for (int i = 0; i < blobs_.count(); ++i) {
    const double area = blobs_.blob(i).area;
    if (area < thresholds_.min_area_fraction * expected_area || area > thresholds_.max_area_fraction * expected_area)
      continue;
    if (best < 0 || blobs_.blob(i).area > blobs_.blob(best).area) best = i;
  }
  return best;
}

int Tracker::nearestBlob(const Vec2& guess, double expected_area, double max_area) const {
  int best = -1;
  double best_distance = 0.0;
  for (int i = 0; i < blobs_.count(); ++i) {
    const Blob& blob = blobs_.blob(i);
    if (blob.area < thresholds_.min_area_fraction * expected_area ||
        blob.area > thresholds_.max_area_fraction * max_area) {
      continue;
    }
    const double distance = (Vec2(blob.cx, blob.cy) - guess).squaredNorm();
    if (best < 0 || distance < best_distance) {
      best = i;
      best_distance = distance;
    }
  }
  return best;
}

cv::Rect Tracker::growBlob(const Blob& blob, cv::Size size) {
  const int m = settings_.mask_margin_px;
  const int x0 = std::max(blob.x0 - m, 0);
  const int x1 = std::min(blob.x1 + m, size.width - 1);
  const int y0 = std::max(blob.y0 - m, 0);
  const int y1 = std::min(blob.y1 + m, size.height - 1);
  const cv::Mat& labels = blobs_.labels();
  // Separable square dilation, each pass a forward and a backward sweep that carries how many
  // more pixels the last blob pixel reaches.
  for (int y = blob.y0; y <= blob.y1; ++y) {
    const int* label = labels.ptr<int>(y);
    unsigned char* spread = spread_.ptr<unsigned char>(y);
    for (int x = x0, reach = 0; x <= x1; ++x, --reach) {
      if (label[x] == blob.label) reach = m + 1;
      spread[x] = reach > 0;
    }
    for (int x = x1, reach = 0; x >= x0; --x, --reach) {
      if (label[x] == blob.label) reach = m + 1;
      spread[x] |= reach > 0;
    }
  }
  for (int x = x0; x <= x1; ++x) {
    for (int y = y0, reach = 0; y <= y1; ++y, --reach) {
      if (y >= blob.y0 && y <= blob.y1 && spread_.at<unsigned char>(y, x)) reach = m + 1;
      grown_.at<unsigned char>(y, x) = reach > 0;
    }
    for (int y = y1, reach = 0; y >= y0; --y, --reach) {
      if (y >= blob.y0 && y <= blob.y1 && spread_.at<unsigned char>(y, x)) reach = m + 1;
      grown_.at<unsigned char>(y, x) |= reach > 0;
    }
  }
  return cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

bool Tracker::cutByRegion(const Blob& blob, const cv::Rect& roi) const {
  const int m = settings_.mask_margin_px;
  return (blob.x0 < m && roi.x > 0) || (blob.y0 < m && roi.y > 0) ||
         (blob.x1 >= roi.width - m && roi.x + roi.width < camera_.width()) ||
         (blob.y1 >= roi.height - m && roi.y + roi.height < camera_.height());
}

bool Tracker::nearImageBorder(const Blob& blob, const cv::Rect& roi) const {
  const int m = settings_.border_margin_px;
  return roi.x + blob.x0 < m || roi.y + blob.y0 < m || roi.x + blob.x1 >= camera_.width() - m ||
         roi.y + blob.y1 >= camera_.height() - m;
}

bool Tracker::measureDroplet(const cv::Mat& frame, const Vec2& guess_px, BlobMeasurement& out) {
  const cv::Rect roi = regionAround(guess_px, droplet_roi_half_px_);
  if (std::min(roi.width, roi.height) < kMinRegionBands * settings_.background_band_px) return false;
  const cv::Rect view(0, 0, roi.width, roi.height);
  channel_ = channel_buffer_(view);
  contrast_ = contrast_buffer_(view);
  binary_ = binary_buffer_(view);
  grown_ = grown_buffer_(view);
  spread_ = spread_buffer_(view);
  for (int y = 0; y < roi.height; ++y) {
    const unsigned char* bgr = frame.ptr<unsigned char>(roi.y + y) + 3 * roi.x;
    float* red = channel_.ptr<float>(y);
    for (int x = 0; x < roi.width; ++x) red[x] = bgr[3 * x + droplet_channel_];
  }
  if (!background_.fit(channel_, settings_.background_band_px, settings_.background_refits,
                       thresholds_.background_outlier_fraction)) {
    return false;
  }
  const float threshold = static_cast<float>(thresholds_.droplet_contrast_threshold);
  for (int y = 0; y < roi.height; ++y) {
    const float* red = channel_.ptr<float>(y);
    float* contrast = contrast_.ptr<float>(y);
    unsigned char* dark = binary_.ptr<unsigned char>(y);
    background_.row(y, roi.width, contrast);
    for (int x = 0; x < roi.width; ++x) {
      contrast[x] = contrast[x] > 0.0f ? 1.0f - red[x] / contrast[x] : 0.0f;
      dark[x] = contrast[x] > threshold;
    }
  }
  if (exclude_coloured_) {
    const int exclusion = static_cast<int>(std::lround(settings_.droplet_colour_exclusion * kFullScale));
    for (int y = 0; y < roi.height; ++y) {
      const unsigned char* bgr = frame.ptr<unsigned char>(roi.y + y) + 3 * roi.x;
      float* contrast = contrast_.ptr<float>(y);
      unsigned char* dark = binary_.ptr<unsigned char>(y);
      for (int x = 0; x < roi.width; ++x) {
        if (tint(bgr + 3 * x, droplet_channel_) > exclusion) {
          contrast[x] = 0.0f;
          dark[x] = 0;
        }
      }
    }
  }
  blobs_.find(binary_);
  const int index = pickBlob(droplet_area_px_);
  if (index < 0) return false;
  const Blob& blob = blobs_.blob(index);
  const cv::Rect box = growBlob(blob, roi.size());
  const Moments moments = weightedMoments(contrast_, grown_, box, blob);
  if (!(moments.mass > 0.0)) return false;
  const double core = coreMean(contrast_, blobs_.labels(), blob, settings_.core_depth_px);
  // A blob too thin to have an inside is weighed against the threshold contrast instead.
  const double full_contrast = core > 0.0 ? core : thresholds_.droplet_contrast_threshold;

  // The sum over pixel centres misses each pixel's own second moment (1/12 px²); the blur
  // adds its variance.
  const double psf = thresholds_.blur_sigma_px;
  Mat2 covariance = moments.covariance + (1.0 / 12.0 - psf * psf) * Mat2::Identity();
  out.centre_px = Vec2(roi.x + blob.cx, roi.y + blob.cy) + moments.offset;
  out.ideal_centre_px = out.centre_px;
  double ideal_pixels_per_pixel = 1.0;
  if (camera_.distorted()) {
    // The lens's local Jacobian maps the shape and the area as an ideal lens would see them.
    Mat2 to_ideal;
    out.ideal_centre_px = idealCentroid(out.centre_px, covariance, to_ideal);
    covariance = to_ideal * covariance * to_ideal.transpose();
    ideal_pixels_per_pixel = to_ideal.determinant();
  }
  shapeFromCovariance(covariance, out.sigma, out.axis_px);
  out.area_ratio = moments.mass / full_contrast * ideal_pixels_per_pixel / droplet_area_px_;
  out.cut_by_region = cutByRegion(blob, roi);
  if (nearImageBorder(blob, roi)) {
    Ellipse ellipse;
    if (fitEllipse(edge_points_.data(), edgePoints(roi, box, full_contrast), ellipse)) {
      // The edge points are ideal pixels (edgePoints): the ellipse is the ideal lens's.
      out.ideal_centre_px = ellipse.centre;
      out.centre_px = camera_.distort(ellipse.centre);
      out.sigma = ellipse.semi_major / ellipse.semi_minor;
      out.axis_px = ellipse.axis;
    }
  }
  return true;
}

std::size_t Tracker::edgePoints(const cv::Rect& roi, const cv::Rect& box, double core_contrast) {
  const double m = settings_.border_margin_px;
  const double max_x = camera_.width() - 1 - m;
  const double max_y = camera_.height() - 1 - m;
  std::size_t count = 0;
  const auto add = [&](double x, double y) {
    const Vec2 p(roi.x + x, roi.y + y);
    if (count < edge_points_.size() && p.x() >= m && p.y() >= m && p.x() <= max_x && p.y() <= max_y) {
      edge_points_[count++] = camera_.undistort(p);
    }
  };
  // Where the covered fraction, contrast / core contrast, passes one half between neighbours.
  const auto crossing = [&](double c0, double c1, double& t) {
    const double w0 = c0 / core_contrast - 0.5;
    const double w1 = c1 / core_contrast - 0.5;
    if (w0 * w1 >= 0.0) return false;
    t = w0 / (w0 - w1);
    return true;
  };
  double t = 0.0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const float* c = contrast_.ptr<float>(y);
    const unsigned char* in = grown_.ptr<unsigned char>(y);
    for (int x = box.x; x + 1 < box.x + box.width; ++x) {
      if ((in[x] || in[x + 1]) && crossing(c[x], c[x + 1], t)) add(x + t, y);
    }
  }
  for (int y = box.y; y + 1 < box.y + box.height; ++y) {
    const float* c = contrast_.ptr<float>(y);
    const float* c_next = contrast_.ptr<float>(y + 1);
    const unsigned char* in = grown_.ptr<unsigned char>(y);
    const unsigned char* in_next = grown_.ptr<unsigned char>(y + 1);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if ((in[x] || in_next[x]) && crossing(c[x], c_next[x], t)) add(x, y + t);
    }
  }
  return count;
}

bool Tracker::scoreRegion(const cv::Mat& frame, int k, const cv::Rect& roi) {
  const TrackedObject& o = objects_[static_cast<std::size_t>(k)];
  const cv::Rect view(0, 0, roi.width, roi.height);
  contrast_ = contrast_buffer_(view);
  binary_ = binary_buffer_(view);
  grown_ = grown_buffer_(view);
  spread_ = spread_buffer_(view);
  const float cut = static_cast<float>(threshold(o));
  if (!o.rig_ball && o.colour == ObjectColour::kWhite) {
    // Brighter than the lit floor in every channel: the darkest channel against its background.
    if (std::min(roi.width, roi.height) < kMinRegionBands * settings_.background_band_px) return false;
    channel_ = channel_buffer_(view);
    for (int y = 0; y < roi.height; ++y) {
      const unsigned char* bgr = frame.ptr<unsigned char>(roi.y + y) + 3 * roi.x;
      float* darkest = channel_.ptr<float>(y);
      for (int x = 0; x < roi.width; ++x) {
        // The droplet's pixels are neither the object nor its background: the fit skips them.
        darkest[x] = has_droplet_ && onDroplet(Vec2(roi.x + x, roi.y + y)) ? std::numeric_limits<float>::quiet_NaN()
                                                                           : static_cast<float>(score(o, bgr + 3 * x));
      }
    }
    if (!background_.fit(channel_, settings_.background_band_px, settings_.background_refits,
                         thresholds_.background_outlier_fraction)) {
      return false;
    }
    for (int y = 0; y < roi.height; ++y) {
      const float* darkest = channel_.ptr<float>(y);
      float* contrast = contrast_.ptr<float>(y);
      unsigned char* bright = binary_.ptr<unsigned char>(y);
      background_.row(y, roi.width, contrast);
      for (int x = 0; x < roi.width; ++x) {
        contrast[x] =
            contrast[x] > 0.0f && !std::isnan(darkest[x]) ? std::max(darkest[x] / contrast[x] - 1.0f, 0.0f) : 0.0f;
        bright[x] = contrast[x] > cut;
      }
    }
    return true;
  }
  for (int y = 0; y < roi.height; ++y) {
    const unsigned char* bgr = frame.ptr<unsigned char>(roi.y + y) + 3 * roi.x;
    float* value = contrast_.ptr<float>(y);
    unsigned char* in = binary_.ptr<unsigned char>(y);
    for (int x = 0; x < roi.width; ++x) {
      value[x] = static_cast<float>(score(o, bgr + 3 * x) / kFullScale);
      in[x] = value[x] > cut;
    }
  }
  return true;
}

bool Tracker::onDroplet(const Vec2& px) const {
  const Vec2 d = px - droplet_px_;
  const Vec2 across(-droplet_axis_px_.y(), droplet_axis_px_.x());
  const double m = settings_.white_droplet_exclusion_px;
  const double u = d.dot(droplet_axis_px_) / (droplet_a_px_ + m), v = d.dot(across) / (droplet_b_px_ + m);
  return u * u + v * v < 1.0;
}

void Tracker::keepOwnPixels(int k, const Vec2& own_px, const cv::Rect& roi, const cv::Rect& box) {
  const TrackedObject& own = objects_[static_cast<std::size_t>(k)];
  const Vec2 own_local = own_px - Vec2(roi.x, roi.y);
  for (int j = 0; j < object_count_; ++j) {
    const TrackedObject& other = objects_[static_cast<std::size_t>(j)];
    if (j == k || other.colour != own.colour) continue;
    // Only a neighbour that could share the blob: its disc reaches into the region.
    const Vec2 other_local = other.px - Vec2(roi.x, roi.y);
    if (other_local.x() < -other.radius_px || other_local.y() < -other.radius_px ||
        other_local.x() > roi.width + other.radius_px || other_local.y() > roi.height + other.radius_px) {
      continue;
    }
    for (int y = box.y; y < box.y + box.height; ++y) {
      unsigned char* in = grown_.ptr<unsigned char>(y);
      for (int x = box.x; x < box.x + box.width; ++x) {
        if (!in[x]) continue;
        const Vec2 p(x, y);
        if ((p - other_local).norm() / other.radius_px < (p - own_local).norm() / own.radius_px) in[x] = 0;
      }
    }
  }
}

bool Tracker::measureObject(const cv::Mat& frame, int k, const Vec2& guess_px, BlobMeasurement& out) {
  const TrackedObject& o = objects_[static_cast<std::size_t>(k)];
  const cv::Rect roi = regionAround(guess_px, o.roi_half_px);
  if (roi.width < 1 || roi.height < 1) return false;
  if (!scoreRegion(frame, k, roi)) return false;
  blobs_.find(binary_);
  // Objects of this colour whose discs reach into the region may have merged into one blob.
  double sharing_area = 0.0;
  for (int j = 0; j < object_count_; ++j) {
    const TrackedObject& other = objects_[static_cast<std::size_t>(j)];
    if (other.colour != o.colour) continue;
    const Vec2 local = other.px - Vec2(roi.x, roi.y);
    const bool reaches = local.x() >= -other.radius_px && local.y() >= -other.radius_px &&
                         local.x() <= roi.width + other.radius_px && local.y() <= roi.height + other.radius_px;
    if (j == k || reaches) sharing_area += other.area_px;
  }
  const int index = nearestBlob(guess_px - Vec2(roi.x, roi.y), o.area_px, sharing_area);
  if (index < 0) return false;
  const Blob& blob = blobs_.blob(index);
  const cv::Rect box = growBlob(blob, roi.size());
  if (sharing_area > o.area_px) {
    // Its last position splits a merged blob best; one far from the blob (never seen there, or
    // before an occlusion) says nothing of it, and the blob's centre must do.
    const Vec2 local = o.px - Vec2(roi.x, roi.y);
    const bool credible = local.x() >= blob.x0 - o.radius_px && local.x() <= blob.x1 + o.radius_px &&
                          local.y() >= blob.y0 - o.radius_px && local.y() <= blob.y1 + o.radius_px;
    keepOwnPixels(k, credible ? o.px : guess_px, roi, box);
  }
  const Moments moments = weightedMoments(contrast_, grown_, box, blob);
  if (!(moments.mass > 0.0)) return false;
  const double core = coreMean(contrast_, blobs_.labels(), blob, settings_.core_depth_px);
  out.centre_px = Vec2(roi.x + blob.cx, roi.y + blob.cy) + moments.offset;
  out.ideal_centre_px = out.centre_px;
  if (camera_.distorted()) {
    Mat2 to_ideal;
    const Mat2 covariance =
        moments.covariance + (1.0 / 12.0 - thresholds_.blur_sigma_px * thresholds_.blur_sigma_px) * Mat2::Identity();
    out.ideal_centre_px = idealCentroid(out.centre_px, covariance, to_ideal);
  }
  out.area_ratio = moments.mass / (core > 0.0 ? core : threshold(o)) / o.area_px;
  out.cut_by_region = cutByRegion(blob, roi);
  return true;
}

Vec2 Tracker::idealCentroid(const Vec2& centre_px, const Mat2& covariance, Mat2& to_ideal) const {
  const Vec2 ideal = camera_.undistort(centre_px, &to_ideal);
  // The ideal centroid weighs each image pixel by the ideal area it covers, |J|, and maps it
  // through the lens to second order: ideal(c) + J Σ ∇ln|J| + ½ ∂J:Σ, with the derivatives of
  // J by central differences a pixel either side.
  std::array<Mat2, 2> slope;
  Vec2 log_area_slope;
  for (int k = 0; k < 2; ++k) {
    Mat2 ahead, behind;
    const Vec2 step = kLensDerivativeStepPx * Vec2::Unit(k);
    camera_.undistort(centre_px + step, &ahead);
    camera_.undistort(centre_px - step, &behind);
    slope[static_cast<std::size_t>(k)] = (ahead - behind) / (2.0 * kLensDerivativeStepPx);
    log_area_slope(k) =
        (ahead.determinant() - behind.determinant()) / (2.0 * kLensDerivativeStepPx * to_ideal.determinant());
  }
  Vec2 curvature = Vec2::Zero();
  for (int j = 0; j < 2; ++j) {
    for (int k = 0; k < 2; ++k) curvature += 0.5 * covariance(j, k) * slope[static_cast<std::size_t>(k)].col(j);
  }
  return ideal + to_ideal * covariance * log_area_slope + curvature;
}

void Tracker::prepareCoarse(const cv::Mat& frame) {
  if (coarse_ready_) return;
  const int b = settings_.acquisition_block_px;
  const int blocks = coarse_red_.cols;
  const float scale = 1.0f / static_cast<float>(b * b);
  for (int by = 0; by < coarse_red_.rows; ++by) {
    float* red = coarse_red_.ptr<float>(by);
    float* tinted = coarse_tint_.ptr<float>(by);
    std::fill(red, red + blocks, 0.0f);
    std::fill(tinted, tinted + blocks, 0.0f);
    for (cv::Mat& slot : coarse_scores_) {
      if (!slot.empty()) std::fill(slot.ptr<float>(by), slot.ptr<float>(by) + blocks, 0.0f);
    }
    // One pass per score over each pixel row: the score is fixed inside the pass, so each is
    // a tight loop (a switch per pixel and score cost the full-frame search 7 times its time).
    for (int k = 0; k < b; ++k) {
      const unsigned char* bgr = frame.ptr<unsigned char>(by * b + k);
      const int droplet = droplet_channel_;
      addBlockSums(bgr, blocks, b, red, [droplet](const unsigned char* px) { return int{px[droplet]}; });
      if (exclude_coloured_) {
        addBlockSums(bgr, blocks, b, tinted, [droplet](const unsigned char* px) { return tint(px, droplet); });
      }
      for (int slot = 0; slot < kScoreSlots; ++slot) {
        cv::Mat& scores = coarse_scores_[static_cast<std::size_t>(slot)];
        if (scores.empty()) continue;
        float* row = scores.ptr<float>(by);
        if (slot == kRigBallSlot) {
          const int ball = ball_channel_;
          const int reference = ball_reference_channel_;
          addBlockSums(bgr, blocks, b, row,
                       [ball, reference](const unsigned char* px) { return px[ball] - px[reference]; });
        } else {
          addColourBlockSums(static_cast<ObjectColour>(slot), bgr, blocks, b, row);
        }
      }
    }
    for (int bx = 0; bx < blocks; ++bx) {
      red[bx] *= scale;
      tinted[bx] *= scale / static_cast<float>(kFullScale);
    }
    for (int slot = 0; slot < kScoreSlots; ++slot) {
      if (coarse_scores_[static_cast<std::size_t>(slot)].empty()) continue;
      // White's score is a brightness, weighed against its background when it is searched.
      const float to_score =
          slot == static_cast<int>(ObjectColour::kWhite) ? scale : scale / static_cast<float>(kFullScale);
      float* row = coarse_scores_[static_cast<std::size_t>(slot)].ptr<float>(by);
      for (int bx = 0; bx < blocks; ++bx) row[bx] *= to_score;
    }
  }
  coarse_ready_ = true;
}

bool Tracker::acquireDroplet(Vec2& guess_px) {
  const int rows = coarse_red_.rows;
  const int cols = coarse_red_.cols;
  // A band as wide as the image samples all of it: the lighting over the whole frame.
  if (!background_.fit(coarse_red_, std::max(rows, cols), settings_.background_refits,
                       thresholds_.background_outlier_fraction, settings_.acquisition_fit_step)) {
    return false;
  }
  binary_ = binary_buffer_(cv::Rect(0, 0, cols, rows));
  // The contrast buffer serves as the row of background values.
  float* background = contrast_buffer_.ptr<float>(0);
  const float threshold = static_cast<float>(thresholds_.droplet_contrast_threshold);
  for (int y = 0; y < rows; ++y) {
    const float* red = coarse_red_.ptr<float>(y);
    unsigned char* dark = binary_.ptr<unsigned char>(y);
    background_.row(y, cols, background);
    const float* tinted = coarse_tint_.ptr<float>(y);
    const float exclusion = static_cast<float>(settings_.droplet_colour_exclusion);
    for (int x = 0; x < cols; ++x) {
      dark[x] = background[x] > 0.0f && 1.0f - red[x] / background[x] > threshold && tinted[x] <= exclusion;
    }
  }
  blobs_.find(binary_);
  const int index = pickBlob(coarse_droplet_area_);
  if (index < 0) return false;
  const int b = settings_.acquisition_block_px;
  // Block (i, j) averages pixels i b .. i b + b - 1: its centre is at i b + (b - 1) / 2.
  guess_px = Vec2(blobs_.blob(index).cx * b + 0.5 * (b - 1), blobs_.blob(index).cy * b + 0.5 * (b - 1));
  return true;
}

bool Tracker::acquireObject(int k, Vec2& guess_px) {
  const TrackedObject& o = objects_[static_cast<std::size_t>(k)];
  const bool white = !o.rig_ball && o.colour == ObjectColour::kWhite;
  const cv::Mat& values = coarse_scores_[static_cast<std::size_t>(scoreSlot(o.rig_ball, o.colour))];
  const int rows = values.rows;
  const int cols = values.cols;
  const int b = settings_.acquisition_block_px;
  const float cut = static_cast<float>(threshold(o));
  if (white && !background_.fit(values, std::max(rows, cols), settings_.background_refits,
                                thresholds_.background_outlier_fraction, settings_.acquisition_fit_step)) {
    return false;
  }
  binary_ = binary_buffer_(cv::Rect(0, 0, cols, rows));
  float* background = contrast_buffer_.ptr<float>(0);
  for (int y = 0; y < rows; ++y) {
    const float* value = values.ptr<float>(y);
    unsigned char* in = binary_.ptr<unsigned char>(y);
    if (white) {
      background_.row(y, cols, background);
      for (int x = 0; x < cols; ++x) in[x] = background[x] > 0.0f && value[x] / background[x] - 1.0f > cut;
    } else {
      for (int x = 0; x < cols; ++x) in[x] = value[x] > cut;
    }
  }
  blobs_.find(binary_);
  // Block (i, j) averages pixels i b .. i b + b - 1: its centre is at i b + (b - 1) / 2.
  const auto centre = [&](const Blob& blob) { return Vec2(blob.cx * b + 0.5 * (b - 1), blob.cy * b + 0.5 * (b - 1)); };
  // Objects of this colour that touch show as one blob: it may be as large as all of them.
  double colour_area = 0.0;
  for (int j = 0; j < object_count_; ++j) {
    if (objects_[static_cast<std::size_t>(j)].colour == o.colour)
      colour_area += objects_[static_cast<std::size_t>(j)].area_px;
  }
  const double coarse_area = o.area_px / (b * b);
  // The blob around where it was first; else the one whose size is most like its own, and of
  // those the nearest.
  int best = -1;
  bool best_near = false;
  double best_mismatch = 0.0;
  double best_distance = 0.0;
  for (int i = 0; i < blobs_.count(); ++i) {
    const Blob& blob = blobs_.blob(i);
    if (blob.area < thresholds_.min_area_fraction * coarse_area ||
        blob.area > thresholds_.max_area_fraction * colour_area / (b * b)) {
      continue;
    }
    // How far the object's last position is from the blob's box (0 inside it), in pixels.
    const Vec2 low(blob.x0 * b, blob.y0 * b), high(blob.x1 * b + b - 1, blob.y1 * b + b - 1);
    const double distance = (o.px - o.px.cwiseMax(low).cwiseMin(high)).norm();
    // A blob away from where it was, with another known object of its colour inside, is that
    // one's.
    bool taken = false;
    for (int j = 0; j < object_count_ && !taken && distance > o.radius_px; ++j) {
      const TrackedObject& other = objects_[static_cast<std::size_t>(j)];
      taken = j != k && other.known && other.colour == o.colour && other.px.x() >= low.x() &&
              other.px.x() <= high.x() && other.px.y() >= low.y() && other.px.y() <= high.y();
    }
    if (taken) continue;
    const bool near = distance <= o.radius_px;
    const double mismatch = std::abs(std::log(blob.area / coarse_area));
    const bool better = best < 0 || (near != best_near           ? near
                                     : near                      ? distance < best_distance
                                     : mismatch != best_mismatch ? mismatch < best_mismatch
                                                                 : distance < best_distance);
    if (better) {
      best = i;
      best_near = near;
      best_mismatch = mismatch;
      best_distance = distance;
    }
  }
  if (best < 0) return false;
  guess_px = centre(blobs_.blob(best));
  return true;
}

}  // namespace ferro::estimation
