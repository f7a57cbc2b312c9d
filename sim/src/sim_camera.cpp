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

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SimCameraSettings: " + what);
}

bool isReflectance(const Reflectance& r) { return (r.array() >= 0.0).all() && (r.array() <= 1.0).all(); }

const SimCameraSettings& validated(const SimCameraSettings& s) {
  require(s.illumination > 0.0 && s.illumination <= 1000.0, "illumination must lie in (0, 1000]");
  require(s.vignetting >= 0.0 && s.vignetting < 1.0, "vignetting must lie in [0, 1)");
  require(std::abs(s.lighting_gradient) < 1.0, "|lighting_gradient| must be < 1");
  require(isReflectance(s.floor) && isReflectance(s.droplet) && isReflectance(s.ball) && isReflectance(s.wall) &&
              isReflectance(s.outside),
          "reflectances must lie in [0, 1]");
  require(s.wall_thickness_m >= 0.0, "wall_thickness_m must be >= 0");
  require(s.noise_grey >= 0.0 && s.noise_grey <= 100.0, "noise_grey must lie in [0, 100]");
  require(s.blur_sigma_px >= 0.0 && s.blur_sigma_px <= 10.0, "blur_sigma_px must lie in [0, 10]");
  require(s.supersampling >= 1 && s.supersampling <= 64, "supersampling must lie in 1..64");
  require(s.noise_pool_frames >= 1, "noise_pool_frames must be >= 1");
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
      for (int k = 1; k <= r; ++k) sum += kernel[static_cast<std::size_t>(k)] * (in[reflect(x - k, src.cols)] + in[reflect(x + k, src.cols)]);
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

SimCamera::SimCamera(const Rig& rig, const SimCameraSettings& settings)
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

  illumination_.create(height, width, CV_32F);
  scene_sharp_.create(height, width, CV_32FC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Vec2 p(x, y);
      const double rho = (p - centre).norm();
      const double light = settings_.illumination * (1.0 - settings_.vignetting * (rho / corner) * (rho / corner)) *
                           (1.0 + settings_.lighting_gradient * (p - centre).dot(gradient) / edge);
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
  patch_buffer_.create(height, width, CV_32FC3);
  blur_tmp_buffer_.create(height, width, CV_32FC3);
  blurred_buffer_.create(height, width, CV_32FC3);
  blur(scene_sharp_, blur_tmp_buffer_, blurred_buffer_, kernel_);
  blurred_buffer_.convertTo(background_, CV_16SC3, kFixedScale);
  work_.create(height, width, CV_16SC3);

  const int frame_values = width * height * 3;
  noise_pool_.create(1, settings_.noise_pool_frames * frame_values + frame_values, CV_16S);
  rng_.fill(noise_pool_, cv::RNG::NORMAL, 0.0, settings_.noise_grey * kFixedScale);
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

void SimCamera::render(const PlantState& state, cv::Mat& image) {
  const double m_per_px = camera_.metresPerPixel();
  const Footprint footprint = Footprint::fromSigma(state.droplet_position, state.droplet_axis, state.droplet_sigma,
                                                   rig_.droplet.footprint_radius_m);
  droplet_px_ = camera_.toIdeal(footprint.center);
  droplet_axis_px_ = camera_.toImageDirection(footprint.axis);
  droplet_a_px_ = footprint.a / m_per_px;
  droplet_b_px_ = footprint.b / m_per_px;
  has_ball_ = state.has_ball;
  ball_px_ = camera_.toIdeal(state.ball_position);
  ball_radius_px_ = 0.5 * rig_.ball.diameter_m / m_per_px;

  background_.copyTo(work_);
  // Coverage reaches one pixel past the edge, the blur its radius further.
  const int reach = 1 + blurRadius();
  const Vec2& n = droplet_axis_px_;
  const Vec2 droplet_extent(std::hypot(droplet_a_px_ * n.x(), droplet_b_px_ * n.y()),
                            std::hypot(droplet_a_px_ * n.y(), droplet_b_px_ * n.x()));
  renderPatch(objectBox(droplet_px_, droplet_extent, reach));
  if (has_ball_) renderPatch(objectBox(ball_px_, Vec2(ball_radius_px_, ball_radius_px_), reach));

  image.create(work_.rows, work_.cols, CV_8UC3);
  const int row_values = work_.cols * 3;
  const std::int16_t* noise = noise_pool_.ptr<std::int16_t>(0) +
                              rng_.uniform(0, noise_pool_.cols - work_.rows * row_values + 1);
  for (int y = 0; y < work_.rows; ++y, noise += row_values) {
    const std::int16_t* in = work_.ptr<std::int16_t>(y);
    unsigned char* out = image.ptr<unsigned char>(y);
    for (int i = 0; i < row_values; ++i) {
      const int value = (in[i] + noise[i] + kRoundHalf) >> kFractionBits;
      out[i] = static_cast<unsigned char>(std::clamp(value, 0, 255));
    }
  }
}

void SimCamera::renderPatch(const cv::Rect& inner) {
  if (inner.empty()) return;
  const int r = blurRadius();
  const cv::Rect expanded =
      cv::Rect(inner.x - r, inner.y - r, inner.width + 2 * r, inner.height + 2 * r) & cv::Rect(0, 0, work_.cols, work_.rows);
  const cv::Rect view(0, 0, expanded.width, expanded.height);
  cv::Mat sharp = patch_buffer_(view);
  cv::Mat tmp = blur_tmp_buffer_(view);
  cv::Mat blurred = blurred_buffer_(view);
  const cv::Vec3f droplet = toVec(settings_.droplet), ball = toVec(settings_.ball);
  for (int y = 0; y < expanded.height; ++y) {
    const int gy = expanded.y + y;
    const cv::Vec3f* scene = scene_sharp_.ptr<cv::Vec3f>(gy) + expanded.x;
    const float* light = illumination_.ptr<float>(gy) + expanded.x;
    cv::Vec3f* out = sharp.ptr<cv::Vec3f>(y);
    for (int x = 0; x < expanded.width; ++x) {
      const int gx = expanded.x + x;
      const IdealPixel pixel = idealPixel(gx, gy);
      // The ball sits on the floor and stands taller than the flat droplet: it is drawn over it.
      const float cd = static_cast<float>(dropletCoverage(pixel));
      const float cb = has_ball_ ? static_cast<float>(ballCoverage(pixel)) : 0.0f;
      const cv::Vec3f under = (1.0f - cd) * scene[x] + (cd * light[x]) * droplet;
      out[x] = (1.0f - cb) * under + (cb * light[x]) * ball;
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

double SimCamera::dropletCoverage(const IdealPixel& pixel) const {
  const Vec2& n = droplet_axis_px_;
  const double a = droplet_a_px_;
  const double b = droplet_b_px_;
  const double dx = pixel.centre.x() - droplet_px_.x();
  const double dy = pixel.centre.y() - droplet_px_.y();
  const double u = (dx * n.x() + dy * n.y()) / a;
  const double v = (dy * n.x() - dx * n.y()) / b;
  // A point at normalised radius r lies on the footprint scaled by r; the footprint contains
  // the disc of radius b, so that scaled ellipse is at least |r - 1| b from the edge.
  const double r = std::hypot(u, v);
  if ((1.0 - r) * b >= pixel.half_diagonal) return 1.0;
  if ((r - 1.0) * b >= pixel.half_diagonal) return 0.0;
  const int s = settings_.supersampling;
  const double step = 1.0 / s;
  const double first = -0.5 + 0.5 * step;
  int inside = 0;
  for (int i = 0; i < s; ++i) {
    const double sy0 = dy + first + i * step;
    for (int j = 0; j < s; ++j) {
      const Vec2 lens = lensCorrection(pixel.to_ideal, first + j * step, first + i * step);
      const double sx = dx + first + j * step + lens.x();
      const double sy = sy0 + lens.y();
      const double su = (sx * n.x() + sy * n.y()) / a;
      const double sv = (sy * n.x() - sx * n.y()) / b;
      inside += su * su + sv * sv <= 1.0;
    }
  }
  return static_cast<double>(inside) / (s * s);
}

double SimCamera::ballCoverage(const IdealPixel& pixel) const {
  const double dx = pixel.centre.x() - ball_px_.x();
  const double dy = pixel.centre.y() - ball_px_.y();
  const double distance = std::hypot(dx, dy);
  if (ball_radius_px_ - distance >= pixel.half_diagonal) return 1.0;
  if (distance - ball_radius_px_ >= pixel.half_diagonal) return 0.0;
  const int s = settings_.supersampling;
  const double step = 1.0 / s;
  const double first = -0.5 + 0.5 * step;
  const double r2 = ball_radius_px_ * ball_radius_px_;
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
