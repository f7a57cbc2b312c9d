#include "ferro/sim/sim_camera.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ferro/estimation/camera_model.hpp"
#include "ferro/model/deformation.hpp"

namespace ferro::sim {
namespace {

/// Frames are composed in 16-bit fixed point with this many fractional bits, so that blurred
/// edges and noise are rounded to 8 bits once, at the end.
constexpr int kFractionBits = 4;
constexpr double kFixedScale = 1 << kFractionBits;
constexpr int kRoundHalf = 1 << (kFractionBits - 1);
/// A pixel whose centre is at least half its diagonal from an edge lies wholly on one side.
constexpr double kHalfDiagonal = 0.70710678118654752;
/// Samples per pixel side for the static scene's edges (the dish wall), rendered once.
constexpr int kSceneSupersampling = 4;
/// The blur kernel reaches this many standard deviations.
constexpr double kBlurReachSigmas = 3.0;
/// With shot noise the pool holds unit normal samples at this scale, and noise_scale_ each
/// grey level's standard deviation in fixed point times 2^kNoiseScaleBits / kUnitNoise.
constexpr double kUnitNoise = 64.0;
constexpr int kNoiseScaleBits = 10;
/// The flicker's gain is applied in fixed point with this many fractional bits.
constexpr int kGainBits = 12;
/// A highlight is drawn out to this many of its standard deviations.
constexpr double kHighlightReachSigmas = 4.0;
/// The highlight stays this far inside the footprint (as a fraction of its normalised radius)
/// when the lamp is so low that the dome's reflection would leave it.
constexpr double kHighlightMaxRadius = 0.8;
/// Motion blur: at least one drawn position per this many pixels of travel over the exposure.
constexpr double kExposureSamplePx = 0.25;
/// The diffuser's blotches: plane waves summed to a smooth random field of unit variance.
constexpr int kLightWaves = 24;
/// Keeps the diffuser's pattern apart from the sensor noise of the same seed.
constexpr std::uint64_t kLightStreamSalt = 0x2545F4914F6CDD1DULL;
/// The widest the teardrop makes its blunt end, relative to its ellipse: 1 + taper x / R0 with
/// the largest taper at the longest reach (2 R0).
constexpr double kTeardropWidening = 1.0 + 2.0 * kMaxTeardropTaper;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SimCameraSettings: " + what);
}

bool isReflectance(const Reflectance& r) { return (r.array() >= 0.0).all() && (r.array() <= 1.0).all(); }

const SimCameraSettings& validated(const SimCameraSettings& s) {
  require(s.illumination > 0.0 && s.illumination <= 1000.0, "illumination must lie in (0, 1000]");
  require(s.vignetting >= 0.0 && s.vignetting < 1.0, "vignetting must lie in [0, 1)");
  require(std::abs(s.lighting_gradient) < 1.0, "|lighting_gradient| must be < 1");
  require(isReflectance(s.floor) && isReflectance(s.droplet) && isReflectance(s.ball) && isReflectance(s.wall) &&
              isReflectance(s.outside) && isReflectance(s.green) && isReflectance(s.blue) && isReflectance(s.yellow) &&
              isReflectance(s.white) && isReflectance(s.obstacle),
          "reflectances must lie in [0, 1]");
  require(s.wall_thickness_m >= 0.0, "wall_thickness_m must be >= 0");
  require(s.noise_grey >= 0.0 && s.noise_grey <= 100.0, "noise_grey must lie in [0, 100]");
  require(s.blur_sigma_px >= 0.0 && s.blur_sigma_px <= 10.0, "blur_sigma_px must lie in [0, 10]");
  require(s.supersampling >= 1 && s.supersampling <= 64, "supersampling must lie in 1..64");
  require(s.noise_pool_frames >= 1, "noise_pool_frames must be >= 1");
  require(s.exposure_s >= 0.0 && s.exposure_s <= 1.0, "exposure_s must lie in [0, 1]");
  require(s.highlight_brightness >= 0.0 && s.highlight_brightness <= 10.0, "highlight_brightness must lie in [0, 10]");
  require(s.highlight_radius_m > 0.0, "highlight_radius_m must be > 0");
  require(s.lamp_position_m.allFinite() && s.lamp_position_m.z() > 0.0,
          "lamp_position_m must be finite, above the dish");
  require(s.camera_height_m > 0.0 && s.droplet_height_m > 0.0, "camera_height_m and droplet_height_m must be > 0");
  require(s.meniscus_brightness >= 0.0 && s.meniscus_brightness <= 1.0, "meniscus_brightness must lie in [0, 1]");
  require(s.meniscus_width_m > 0.0, "meniscus_width_m must be > 0");
  require(s.meniscus_lamp_contrast >= 0.0 && s.meniscus_lamp_contrast <= 1.0,
          "meniscus_lamp_contrast must lie in [0, 1]");
  require(s.flicker >= 0.0 && s.flicker < 0.2, "flicker must lie in [0, 0.2)");
  require(s.uneven_light >= 0.0 && s.uneven_light < 0.2, "uneven_light must lie in [0, 0.2)");
  require(s.uneven_light_length_m > 0.0, "uneven_light_length_m must be > 0");
  require(s.electrons_per_grey >= 0.0, "electrons_per_grey must be >= 0");
  return s;
}

/// What the lens adds to a sub-sample's offset (ox, oy) within a pixel, in ideal pixels: the
/// local Jacobian less the identity, so that the sum with the plain offset is the lens's
/// offset, and with an ideal lens the correction is exactly zero (the frame is bit for bit the
/// one the renderer drew before it knew of lenses).
Vec2 lensCorrection(const Mat2& to_ideal, double ox, double oy) {
  return Vec2((to_ideal(0, 0) - 1.0) * ox + to_ideal(0, 1) * oy, to_ideal(1, 0) * ox + (to_ideal(1, 1) - 1.0) * oy);
}

/// How far a pixel's corners reach from its centre in ideal pixels, through the lens's local
/// Jacobian (kHalfDiagonal for an ideal lens).
double idealHalfDiagonal(const Mat2& to_ideal) {
  return std::max((to_ideal * Vec2(0.5, 0.5)).norm(), (to_ideal * Vec2(0.5, -0.5)).norm());
}

cv::Vec3f toVec(const Reflectance& r) {
  return cv::Vec3f(static_cast<float>(r(0)), static_cast<float>(r(1)), static_cast<float>(r(2)));
}

/// Reflect-101 border, as OpenCV's default: index -1 reads 1, index n reads n - 2.
int reflect(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * n - 2 - i;
  return i;
}

/// Separable blur of a CV_32FC3 image with the symmetric kernel k[0..r] (k[0] the centre).
void blur(const cv::Mat& src, cv::Mat& tmp, cv::Mat& dst, const std::vector<float>& kernel) {
  const int r = static_cast<int>(kernel.size()) - 1;
  for (int y = 0; y < src.rows; ++y) {
    const cv::Vec3f* in = src.ptr<cv::Vec3f>(y);
    cv::Vec3f* out = tmp.ptr<cv::Vec3f>(y);
    for (int x = 0; x < src.cols; ++x) {
      cv::Vec3f sum = kernel[0] * in[x];
      for (int k = 1; k <= r; ++k)
        sum += kernel[static_cast<std::size_t>(k)] * (in[reflect(x - k, src.cols)] + in[reflect(x + k, src.cols)]);
      out[x] = sum;
    }
  }
  for (int y = 0; y < src.rows; ++y) {
    cv::Vec3f* out = dst.ptr<cv::Vec3f>(y);
    const cv::Vec3f* centre = tmp.ptr<cv::Vec3f>(y);
    for (int x = 0; x < src.cols; ++x) out[x] = kernel[0] * centre[x];
    for (int k = 1; k <= r; ++k) {
      const cv::Vec3f* above = tmp.ptr<cv::Vec3f>(reflect(y - k, src.rows));
      const cv::Vec3f* below = tmp.ptr<cv::Vec3f>(reflect(y + k, src.rows));
      for (int x = 0; x < src.cols; ++x) out[x] += kernel[static_cast<std::size_t>(k)] * (above[x] + below[x]);
    }
  }
}

const Reflectance& reflectanceOf(ObjectColour colour, const SimCameraSettings& s) {
  switch (colour) {
    case ObjectColour::kRed:
      return s.ball;
    case ObjectColour::kGreen:
      return s.green;
    case ObjectColour::kBlue:
      return s.blue;
    case ObjectColour::kYellow:
      return s.yellow;
    case ObjectColour::kWhite:
      return s.white;
  }
  return s.ball;
}

/// Signed distance of point p from an obstacle's edge [px]: < 0 inside.
double obstacleDistance(const Vec2& p, const Vec2& from, const Vec2& to, double radius) {
  const Vec2 along = to - from;
  const double length2 = along.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - from).dot(along) / length2, 0.0, 1.0) : 0.0;
  return (p - from - t * along).norm() - radius;
}

std::vector<float> gaussianKernel(double sigma) {
  const int r = sigma > 0.0 ? static_cast<int>(std::ceil(kBlurReachSigmas * sigma)) : 0;
  std::vector<float> kernel(static_cast<std::size_t>(r) + 1, 1.0f);
  double sum = 1.0;
  for (int k = 1; k <= r; ++k) {
    const double w = std::exp(-0.5 * k * k / (sigma * sigma));
    kernel[static_cast<std::size_t>(k)] = static_cast<float>(w);
    sum += 2.0 * w;
  }
  for (float& w : kernel) w = static_cast<float>(w / sum);
  return kernel;
}

}  // namespace

SimCamera::SimCamera(const Rig& rig, const SimCameraSettings& settings, const Scene& scene)
    : rig_(rig),
      settings_(validated(settings)),
      camera_(rig.camera),
      kernel_(gaussianKernel(settings.blur_sigma_px)),
      rng_(settings.seed) {
  const int width = rig.camera.width_px;
  const int height = rig.camera.height_px;
  const Vec2 centre = rig.camera.centre_px;
  double corner = 0.0;
  double edge = 0.0;
  const Vec2 gradient(std::cos(settings_.lighting_gradient_angle_rad), std::sin(settings_.lighting_gradient_angle_rad));
  for (const Vec2& c : {Vec2(0, 0), Vec2(width - 1, 0), Vec2(0, height - 1), Vec2(width - 1, height - 1)}) {
    corner = std::max(corner, (c - centre).norm());
    edge = std::max(edge, std::abs((c - centre).dot(gradient)));
  }
  const double dish_px = 0.5 * rig.dish_diameter_m / camera_.metresPerPixel();
  const double wall_px = dish_px + settings_.wall_thickness_m / camera_.metresPerPixel();
  const cv::Vec3f floor = toVec(settings_.floor), wall = toVec(settings_.wall), outside = toVec(settings_.outside);
  // The dish is round in ideal pixels, about the world origin; the lens bends it in the image.
  const auto surface = [&](double x, double y) {
    const double r = (camera_.undistort(Vec2(x, y)) - centre).norm();
    return r < dish_px ? floor : r < wall_px ? wall : outside;
  };

  // The diffuser's blotches: random plane waves with Gaussian wavevectors of spread 1/l per
  // axis, in the world, so that they stay where they are on the floor.
  std::array<Eigen::Vector3d, kLightWaves> waves{};
  if (settings_.uneven_light > 0.0) {
    cv::RNG light_rng(settings_.seed ^ kLightStreamSalt);
    for (Eigen::Vector3d& wave : waves) {
      // In GCC's order, last first (ferro/model/random_draws.hpp).
      const double phase = light_rng.uniform(0.0, 2.0 * M_PI);
      const double ky = light_rng.gaussian(1.0 / settings_.uneven_light_length_m);
      const double kx = light_rng.gaussian(1.0 / settings_.uneven_light_length_m);
      wave = Eigen::Vector3d(kx, ky, phase);
    }
  }
  const auto blotches = [&](const Vec2& p_px) {
    if (settings_.uneven_light <= 0.0) return 1.0;
    const Vec2 world = camera_.toWorld(p_px);
    double sum = 0.0;
    for (const Eigen::Vector3d& wave : waves) sum += std::cos(wave.x() * world.x() + wave.y() * world.y() + wave.z());
    return 1.0 + settings_.uneven_light * std::sqrt(2.0 / kLightWaves) * sum;
  };

  illumination_.create(height, width, CV_32F);
  scene_sharp_.create(height, width, CV_32FC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Vec2 p(x, y);
      const double rho = (p - centre).norm();
      const double light = settings_.illumination * (1.0 - settings_.vignetting * (rho / corner) * (rho / corner)) *
                           (1.0 + settings_.lighting_gradient * (p - centre).dot(gradient) / edge) * blotches(p);
      illumination_.at<float>(y, x) = static_cast<float>(light);
      cv::Vec3f reflectance = surface(x, y);
      Mat2 to_ideal;
      const double r = (camera_.undistort(p, &to_ideal) - centre).norm();
      const double half_diagonal = camera_.distorted() ? idealHalfDiagonal(to_ideal) : kHalfDiagonal;
      if (std::abs(r - dish_px) < half_diagonal || std::abs(r - wall_px) < half_diagonal) {
        reflectance = cv::Vec3f(0, 0, 0);
        const int n = kSceneSupersampling;
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < n; ++j) reflectance += surface(x - 0.5 + (j + 0.5) / n, y - 0.5 + (i + 0.5) / n);
        }
        reflectance *= 1.0f / static_cast<float>(n * n);
      }
      scene_sharp_.at<cv::Vec3f>(y, x) = static_cast<float>(light) * reflectance;
    }
  }
  // The obstacles stand on the floor: part of the static scene, drawn by their pixel coverage,
  // their shapes in ideal pixels as the dish's.
  work_.create(height, width, CV_16SC3);
  const int n = kSceneSupersampling;
  const double m_per_px = camera_.metresPerPixel();
  for (const Obstacle& obstacle : scene.obstacles) {
    const Vec2 from = camera_.toIdeal(obstacle.from);
    const Vec2 to = camera_.toIdeal(obstacle.to);
    const double radius = obstacle.radius_m / m_per_px;
    const cv::Rect box = objectBox(0.5 * (from + to), 0.5 * (to - from).cwiseAbs() + Vec2(radius, radius), 1);
    const cv::Vec3f dark = toVec(settings_.obstacle);
    for (int y = box.y; y < box.y + box.height; ++y) {
      for (int x = box.x; x < box.x + box.width; ++x) {
        const IdealPixel pixel = idealPixel(x, y);
        const double d = obstacleDistance(pixel.centre, from, to, radius);
        if (d >= pixel.half_diagonal) continue;
        double covered = 1.0;
        if (d > -pixel.half_diagonal) {
          int inside = 0;
          for (int i = 0; i < n; ++i) {
            for (int j = 0; j < n; ++j) {
              const Vec2 sample = camera_.undistort(Vec2(x - 0.5 + (j + 0.5) / n, y - 0.5 + (i + 0.5) / n));
              inside += obstacleDistance(sample, from, to, radius) <= 0.0;
            }
          }
          covered = static_cast<double>(inside) / (n * n);
        }
        const float c = static_cast<float>(covered);
        cv::Vec3f& value = scene_sharp_.at<cv::Vec3f>(y, x);
        value = (1.0f - c) * value + (c * illumination_.at<float>(y, x)) * dark;
      }
    }
  }
  scene_objects_ = static_cast<int>(scene.objects.size());
  if (scene_objects_ > kMaxObjects)
    throw std::invalid_argument("SimCamera: the scene holds more than kMaxObjects objects");
  if (scene_objects_ == 0) {
    objects_[0] = DrawnObject{Vec2::Zero(), Vec2::Zero(), 0.5 * rig.ball.diameter_m / m_per_px, toVec(settings_.ball)};
  }
  for (int i = 0; i < scene_objects_; ++i) {
    const SceneObject& object = scene.objects[static_cast<std::size_t>(i)];
    objects_[static_cast<std::size_t>(i)] = DrawnObject{Vec2::Zero(), Vec2::Zero(), 0.5 * object.diameter_m / m_per_px,
                                                        toVec(reflectanceOf(object.colour, settings_))};
  }

  patch_buffer_.create(height, width, CV_32FC3);
  blur_tmp_buffer_.create(height, width, CV_32FC3);
  blurred_buffer_.create(height, width, CV_32FC3);
  blur(scene_sharp_, blur_tmp_buffer_, blurred_buffer_, kernel_);
  blurred_buffer_.convertTo(background_, CV_16SC3, kFixedScale);

  const int frame_values = width * height * 3;
  noise_pool_.create(1, settings_.noise_pool_frames * frame_values + frame_values, CV_16S);
  if (settings_.electrons_per_grey > 0.0) {
    rng_.fill(noise_pool_, cv::RNG::NORMAL, 0.0, kUnitNoise);
    for (std::size_t level = 0; level < noise_scale_.size(); ++level) {
      const double sigma = std::sqrt(settings_.noise_grey * settings_.noise_grey +
                                     static_cast<double>(level) / settings_.electrons_per_grey);
      noise_scale_[level] = static_cast<int>(std::lround(sigma * kFixedScale * (1 << kNoiseScaleBits) / kUnitNoise));
    }
  } else {
    rng_.fill(noise_pool_, cv::RNG::NORMAL, 0.0, settings_.noise_grey * kFixedScale);
  }
}

bool SimCamera::grab(hardware::Frame& frame) {
  render(scene_, frame.image);
  frame.t_s = scene_.t_s;
  frame.index = frames_++;
  return true;
}

cv::Rect SimCamera::objectBox(const Vec2& centre_px, const Vec2& half_extent_px, int margin) const {
  Vec2 low = centre_px - half_extent_px;
  Vec2 high = centre_px + half_extent_px;
  if (camera_.distorted()) {
    // The lens bends the ideal box's edges: its corners and edge midpoints, one pixel further
    // out for the bulge between them, bound the object in the image.
    const Vec2 c = centre_px;
    const Vec2 h = half_extent_px;
    low = high = camera_.distort(c);
    for (int i = -1; i <= 1; ++i) {
      for (int j = -1; j <= 1; ++j) {
        const Vec2 p = camera_.distort(c + Vec2(i * h.x(), j * h.y()));
        low = low.cwiseMin(p);
        high = high.cwiseMax(p);
      }
    }
    low -= Vec2::Ones();
    high += Vec2::Ones();
  }
  const int x0 = static_cast<int>(std::floor(low.x())) - margin;
  const int y0 = static_cast<int>(std::floor(low.y())) - margin;
  const int x1 = static_cast<int>(std::ceil(high.x())) + margin;
  const int y1 = static_cast<int>(std::ceil(high.y())) + margin;
  if (!(x1 >= x0 && y1 >= y0)) return cv::Rect();
  return cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1) & cv::Rect(0, 0, work_.cols, work_.rows);
}

int SimCamera::exposureSamples(double travel_px) {
  return std::clamp(static_cast<int>(std::ceil(travel_px / kExposureSamplePx)), 1, kMaxExposureSamples);
}

double SimCamera::exposureBefore(int k) const { return 1.0 - (k + 0.5) / samples_; }

Vec2 SimCamera::highlightAt(const Footprint& footprint) const {
  // The dome z = h (1 - (u/a)² - (v/b)²) mirrors the lamp into the camera where its normal,
  // (2 h u / a², 2 h v / b², 1), is along the sum of the unit vectors towards lamp and camera.
  const Eigen::Vector3d at(footprint.center.x(), footprint.center.y(), 0.0);
  const Eigen::Vector3d lamp = (settings_.lamp_position_m - at).normalized();
  const Eigen::Vector3d camera = (Eigen::Vector3d(0.0, 0.0, settings_.camera_height_m) - at).normalized();
  const Eigen::Vector3d halfway = lamp + camera;
  const Vec2 slope = Vec2(halfway.x(), halfway.y()) / halfway.z();
  const Vec2& u = footprint.axis;
  const Vec2 w(-u.y(), u.x());
  const double h = settings_.droplet_height_m;
  // In units of the semi-axes: the normalised position of the reflection on the footprint.
  Vec2 normalised(footprint.a * slope.dot(u) / (2.0 * h), footprint.b * slope.dot(w) / (2.0 * h));
  if (normalised.norm() > kHighlightMaxRadius) normalised *= kHighlightMaxRadius / normalised.norm();
  return footprint.center + footprint.a * normalised.x() * u + footprint.b * normalised.y() * w;
}

void SimCamera::render(const PlantState& state, cv::Mat& image) {
  const double m_per_px = camera_.metresPerPixel();
  const double radius_m = rig_.droplet.footprint_radius_m;
  const Footprint footprint =
      Footprint::fromSigma(state.droplet_position, state.droplet_axis, state.droplet_sigma, radius_m);
  const TeardropOutline outline = teardropOutline(footprint, state.droplet_taper, radius_m);
  droplet_axis_px_ = camera_.toImageDirection(footprint.axis);
  droplet_a_px_ = footprint.a / m_per_px;
  droplet_b_px_ = footprint.b / m_per_px;
  const double taper = state.droplet_taper.norm();
  taper_per_px_ = taper * m_per_px / radius_m;
  if (taper > 0.0) taper_axis_px_ = camera_.toImageDirection(state.droplet_taper / taper);
  highlight_offset_px_ = camera_.toImageDirection(highlightAt(footprint) - footprint.center) / m_per_px;
  const Vec2 lamp_xy(settings_.lamp_position_m.x(), settings_.lamp_position_m.y());
  lamp_direction_px_ = camera_.toImageDirection((lamp_xy - state.droplet_position).normalized());
  const double exposure = settings_.exposure_s;
  const auto place = [&](DrawnObject& object, const Vec2& position, const Vec2& velocity) {
    object.px = camera_.toIdeal(position);
    object.travel_px = camera_.toImageDirection(velocity) * (exposure / m_per_px);
  };
  if (scene_objects_ == 0) {
    drawn_count_ = state.has_ball ? 1 : 0;
    place(objects_[0], state.ball_position, state.ball_velocity);
  } else {
    drawn_count_ = std::min(state.object_count, scene_objects_);
    for (int i = 0; i < drawn_count_; ++i) {
      const ObjectState& object = state.objects[static_cast<std::size_t>(i)];
      place(objects_[static_cast<std::size_t>(i)], object.position, object.velocity);
    }
  }

  // Over the exposure, ending now, each object is drawn at evenly spaced earlier positions.
  const Vec2 droplet_px = camera_.toIdeal(outline.ellipse.center);
  const Vec2 droplet_travel = camera_.toImageDirection(state.droplet_velocity) * (exposure / m_per_px);
  double longest_travel = droplet_travel.norm();
  for (int i = 0; i < drawn_count_; ++i) {
    longest_travel = std::max(longest_travel, objects_[static_cast<std::size_t>(i)].travel_px.norm());
  }
  samples_ = exposureSamples(longest_travel);
  for (int k = 0; k < samples_; ++k)
    droplet_px_[static_cast<std::size_t>(k)] = droplet_px - exposureBefore(k) * droplet_travel;

  background_.copyTo(work_);
  // Coverage reaches one pixel past the edge, the blur its radius further, the motion its travel.
  const int reach = 1 + blurRadius();
  const Vec2& n = droplet_axis_px_;
  const double widening = taper > 0.0 ? kTeardropWidening : 1.0;
  const Vec2 droplet_extent = widening * Vec2(std::hypot(droplet_a_px_ * n.x(), droplet_b_px_ * n.y()),
                                              std::hypot(droplet_a_px_ * n.y(), droplet_b_px_ * n.x())) +
                              0.5 * droplet_travel.cwiseAbs();
  renderPatch(objectBox(droplet_px - 0.5 * droplet_travel, droplet_extent, reach));
  for (int i = 0; i < drawn_count_; ++i) {
    const DrawnObject& object = objects_[static_cast<std::size_t>(i)];
    renderPatch(objectBox(object.px - 0.5 * object.travel_px,
                          Vec2::Constant(object.radius_px) + 0.5 * object.travel_px.cwiseAbs(), reach));
  }

  image.create(work_.rows, work_.cols, CV_8UC3);
  const int row_values = work_.cols * 3;
  const std::int16_t* noise =
      noise_pool_.ptr<std::int16_t>(0) + rng_.uniform(0, noise_pool_.cols - work_.rows * row_values + 1);
  const bool shot_noise = settings_.electrons_per_grey > 0.0;
  const int gain =
      settings_.flicker > 0.0
          ? static_cast<int>(std::lround((1.0 + settings_.flicker * rng_.gaussian(1.0)) * (1 << kGainBits)))
          : 1 << kGainBits;
  for (int y = 0; y < work_.rows; ++y, noise += row_values) {
    const std::int16_t* in = work_.ptr<std::int16_t>(y);
    unsigned char* out = image.ptr<unsigned char>(y);
    if (!shot_noise && gain == 1 << kGainBits) {
      for (int i = 0; i < row_values; ++i) {
        const int value = (in[i] + noise[i] + kRoundHalf) >> kFractionBits;
        out[i] = static_cast<unsigned char>(std::clamp(value, 0, 255));
      }
      continue;
    }
    for (int i = 0; i < row_values; ++i) {
      const int lit = (in[i] * gain) >> kGainBits;
      const int level = std::clamp(lit >> kFractionBits, 0, 255);
      const int spread =
          shot_noise ? (noise[i] * noise_scale_[static_cast<std::size_t>(level)]) >> kNoiseScaleBits : noise[i];
      out[i] = static_cast<unsigned char>(std::clamp((lit + spread + kRoundHalf) >> kFractionBits, 0, 255));
    }
  }
}

void SimCamera::renderPatch(const cv::Rect& inner) {
  if (inner.empty()) return;
  const int r = blurRadius();
  const cv::Rect expanded = cv::Rect(inner.x - r, inner.y - r, inner.width + 2 * r, inner.height + 2 * r) &
                            cv::Rect(0, 0, work_.cols, work_.rows);
  const cv::Rect view(0, 0, expanded.width, expanded.height);
  cv::Mat sharp = patch_buffer_(view);
  cv::Mat tmp = blur_tmp_buffer_(view);
  cv::Mat blurred = blurred_buffer_(view);
  const cv::Vec3f droplet = toVec(settings_.droplet);
  const float per_sample = 1.0f / static_cast<float>(samples_);
  for (int y = 0; y < expanded.height; ++y) {
    const int gy = expanded.y + y;
    const cv::Vec3f* scene = scene_sharp_.ptr<cv::Vec3f>(gy) + expanded.x;
    const float* light = illumination_.ptr<float>(gy) + expanded.x;
    cv::Vec3f* out = sharp.ptr<cv::Vec3f>(y);
    for (int x = 0; x < expanded.width; ++x) {
      const int gx = expanded.x + x;
      const IdealPixel pixel = idealPixel(gx, gy);
      // Averaged over the exposure's positions. The objects sit on the floor and stand taller
      // than the flat droplet: they are drawn over it.
      float cd = 0.0f, added = 0.0f;
      for (int k = 0; k < samples_; ++k) {
        double coverage = 0.0, extra = 0.0;
        dropletAt(k, pixel, coverage, extra);
        cd += static_cast<float>(coverage);
        added += static_cast<float>(extra);
      }
      cd *= per_sample;
      added *= per_sample;
      cv::Vec3f value = (1.0f - cd) * scene[x] + (cd * light[x]) * droplet + cv::Vec3f::all(added * light[x]);
      for (int i = 0; i < drawn_count_; ++i) {
        const DrawnObject& object = objects_[static_cast<std::size_t>(i)];
        float c = 0.0f;
        for (int k = 0; k < samples_; ++k) {
          c += static_cast<float>(
              discCoverage(pixel, object.px - exposureBefore(k) * object.travel_px, object.radius_px));
        }
        c *= per_sample;
        if (c > 0.0f) value = (1.0f - c) * value + (c * light[x]) * object.reflectance;
      }
      out[x] = value;
    }
  }
  blur(sharp, tmp, blurred, kernel_);
  for (int y = inner.y; y < inner.y + inner.height; ++y) {
    const float* in = blurred.ptr<float>(y - expanded.y) + 3 * (inner.x - expanded.x);
    std::int16_t* out = work_.ptr<std::int16_t>(y) + 3 * inner.x;
    for (int i = 0; i < inner.width * 3; ++i) out[i] = cv::saturate_cast<std::int16_t>(in[i] * kFixedScale);
  }
}

SimCamera::IdealPixel SimCamera::idealPixel(int x, int y) const {
  IdealPixel pixel;
  pixel.centre = camera_.undistort(Vec2(x, y), &pixel.to_ideal);
  pixel.half_diagonal = camera_.distorted() ? idealHalfDiagonal(pixel.to_ideal) : kHalfDiagonal;
  return pixel;
}

bool SimCamera::preimage(const Vec2& d, Vec2& q) const {
  q = d;
  if (taper_per_px_ <= 0.0) return true;
  // The teardrop scales the part across its taper by 1 - taper x / R0 (TeardropOutline).
  const Vec2& t = taper_axis_px_;
  const double along = d.dot(t);
  const double width = 1.0 - taper_per_px_ * along;
  if (width <= 0.0) return false;
  const double across = (d.y() * t.x() - d.x() * t.y()) / width;
  q = Vec2(along * t.x() - across * t.y(), along * t.y() + across * t.x());
  return true;
}

void SimCamera::dropletAt(int k, const IdealPixel& pixel, double& coverage, double& added) const {
  const Vec2& n = droplet_axis_px_;
  const double a = droplet_a_px_;
  const double b = droplet_b_px_;
  const Vec2 d = pixel.centre - droplet_px_[static_cast<std::size_t>(k)];
  const auto inside = [&](const Vec2& p) {
    Vec2 q;
    if (!preimage(p, q)) return false;
    const double su = (q.x() * n.x() + q.y() * n.y()) / a;
    const double sv = (q.y() * n.x() - q.x() * n.y()) / b;
    return su * su + sv * sv <= 1.0;
  };
  Vec2 q;
  const bool mapped = preimage(d, q);
  const double r = mapped ? std::hypot((q.x() * n.x() + q.y() * n.y()) / a, (q.y() * n.x() - q.x() * n.y()) / b) : 2.0;
  // A point at normalised radius r lies on the ellipse scaled by r, which contains the disc of
  // radius b, so it is at least |r - 1| b from the edge on the ellipse; the teardrop's map
  // shrinks distances by at most its width factor here (less a margin for the pixel's extent).
  const double shrink =
      taper_per_px_ > 0.0 ? std::max(0.1, 1.0 - taper_per_px_ * (std::abs(d.x()) + std::abs(d.y()) + 1.0)) : 1.0;
  coverage = 0.0;
  added = 0.0;
  if (mapped && (1.0 - r) * b * shrink >= pixel.half_diagonal) {
    coverage = 1.0;
  } else if (!mapped || (r - 1.0) * b * shrink < pixel.half_diagonal) {
    const int s = settings_.supersampling;
    const double step = 1.0 / s;
    const double first = -0.5 + 0.5 * step;
    int count = 0;
    for (int i = 0; i < s; ++i) {
      const double sy = d.y() + first + i * step;
      for (int j = 0; j < s; ++j) {
        count += inside(Vec2(d.x() + first + j * step, sy) +
                        lensCorrection(pixel.to_ideal, first + j * step, first + i * step));
      }
    }
    coverage = static_cast<double>(count) / (s * s);
  }
  if (coverage <= 0.0) return;
  const double m_per_px = camera_.metresPerPixel();
  if (settings_.meniscus_brightness > 0.0 && mapped && r > 0.0) {
    // The radial distance to the outline, on the ellipse: (1/r - 1) |q|.
    const double inside_px = std::max(0.0, (1.0 / r - 1.0) * q.norm());
    const double facing = d.norm() > 0.0 ? d.dot(lamp_direction_px_) / d.norm() : 0.0;
    added += settings_.meniscus_brightness * (1.0 + settings_.meniscus_lamp_contrast * facing) *
             std::exp(-inside_px * m_per_px / settings_.meniscus_width_m);
  }
  if (settings_.highlight_brightness > 0.0) {
    const double sigma_px = settings_.highlight_radius_m / m_per_px;
    const double d2 = (d - highlight_offset_px_).squaredNorm();
    if (d2 < kHighlightReachSigmas * kHighlightReachSigmas * sigma_px * sigma_px) {
      added += settings_.highlight_brightness * std::exp(-0.5 * d2 / (sigma_px * sigma_px));
    }
  }
  added *= coverage;
}

double SimCamera::discCoverage(const IdealPixel& pixel, const Vec2& c, double radius) const {
  const double dx = pixel.centre.x() - c.x();
  const double dy = pixel.centre.y() - c.y();
  const double distance = std::hypot(dx, dy);
  if (radius - distance >= pixel.half_diagonal) return 1.0;
  if (distance - radius >= pixel.half_diagonal) return 0.0;
  const int s = settings_.supersampling;
  const double step = 1.0 / s;
  const double first = -0.5 + 0.5 * step;
  const double r2 = radius * radius;
  int inside = 0;
  for (int i = 0; i < s; ++i) {
    const double sy0 = dy + first + i * step;
    for (int j = 0; j < s; ++j) {
      const Vec2 lens = lensCorrection(pixel.to_ideal, first + j * step, first + i * step);
      const double sx = dx + first + j * step + lens.x();
      const double sy = sy0 + lens.y();
      inside += sx * sx + sy * sy <= r2;
    }
  }
  return static_cast<double>(inside) / (s * s);
}

}  // namespace ferro::sim
