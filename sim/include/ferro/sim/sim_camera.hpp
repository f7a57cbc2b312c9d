#pragma once
// The simulated rig camera (design §7): renders a plant state into BGR frames of the rig
// camera's size (512 x 384 on the paper rig), through its camera model — the dish plane's pose
// and the lens's distortion — like the paper's camera sees the dish — the lit floor with vignetting and a lighting
// gradient, the dish wall in the corners, the black droplet with its true deformed footprint, the red ball (or every
// object of the scene in its colour and size, and its obstacles), a little blur and sensor noise — so that the real
// tracker runs on a real image.
//
// What a real camera of the dish adds, each off by default and set by the `paper` profile
// (paperCameraSettings): the lamp's specular highlight on the droplet's dome and the bright
// meniscus at its rim, the teardrop outline the plant gives it in a gradient, motion blur over the
// exposure, flicker, blotchy light from the diffuser, and shot noise.
//
// Edges are drawn by their exact coverage of each pixel (supersampled where an edge crosses a
// pixel), so sub-pixel motion moves the image. The static scene is lit and blurred once; each
// frame composites the objects over it in a patch around them and blurs only that patch. The
// noise comes from a seeded pool of several frames' worth of Gaussian samples, read at a random
// offset per frame: drawing half a million fresh samples would cost more than the tracker.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "ferro/estimation/camera_model.hpp"
#include "ferro/hardware/camera.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"

namespace ferro::sim {

/// Reflectances of a surface in the blue, green and red channels, 0..1.
using Reflectance = Eigen::Vector3d;

struct SimCameraSettings {
  /// Seed of the sensor noise.
  std::uint64_t seed = 1;
  /// Grey level of a white surface at the optical centre (the rig's centre_px).
  double illumination = 250.0;
  /// Fraction by which the light falls off towards the image corners, as (r / r_corner)².
  double vignetting = 0.25;
  /// Fractional change of the light from the optical centre to the image edge along
  /// lighting_gradient_angle_rad (image axes): the lamp is off to one side.
  double lighting_gradient = 0.08;
  double lighting_gradient_angle_rad = 0.6;
  /// The dish floor on its white diffuser.
  Reflectance floor{0.82, 0.82, 0.82};
  /// The ferrofluid: black.
  Reflectance droplet{0.07, 0.07, 0.07};
  /// A red ball. Its red reflectance equals the floor's: the tracker finds the droplet in the
  /// red channel, where a ball touching it then does not show.
  Reflectance ball{0.12, 0.14, 0.82};
  /// The other colours of a scene's objects (issue 15); a red object is drawn as the ball.
  Reflectance green{0.18, 0.70, 0.16};
  Reflectance blue{0.78, 0.32, 0.12};
  Reflectance yellow{0.12, 0.80, 0.86};
  Reflectance white{0.97, 0.97, 0.97};
  /// Walls and posts seen from above: dark plastic, darker than the floor but, in the red
  /// channel, well short of the droplet's contrast so that the tracker does not take them for it.
  Reflectance obstacle{0.52, 0.52, 0.54};
  /// The dish wall (a ring of this thickness outside the rig's dish diameter) and what lies
  /// beyond it; on the paper rig the 70 mm dish reaches just into the image corners.
  Reflectance wall{0.45, 0.47, 0.48};
  Reflectance outside{0.25, 0.25, 0.27};
  double wall_thickness_m = 1.5e-3;
  /// Standard deviation of the sensor noise [grey levels].
  double noise_grey = 2.0;
  /// Standard deviation of the optics' Gaussian blur [px]; 0 = sharp.
  double blur_sigma_px = 0.6;
  /// Samples per pixel side in pixels that an edge crosses.
  int supersampling = 8;
  /// Frames' worth of noise samples in the pool.
  int noise_pool_frames = 4;

  /// Exposure time [s]: moving objects are drawn where they were over it, the exposure ending
  /// at the frame's time (motion blur); 0 = an instant.
  double exposure_s = 0.0;
  /// The lamp's specular highlight on the droplet's dome: its peak, as a fraction of what a
  /// white surface reflects, and its radius (a Gaussian's standard deviation) [m]; 0 = none.
  double highlight_brightness = 0.0;
  double highlight_radius_m = 1.2e-4;
  /// The lamp and the camera relative to the dish centre (x, y in the dish plane as the world's,
  /// z above it) [m], and the height of the droplet's dome [m]: the highlight sits where the
  /// dome's normal halves the angle between them, so it moves as the droplet does.
  Eigen::Vector3d lamp_position_m{-0.08, 0.10, 0.20};
  double camera_height_m = 0.30;
  double droplet_height_m = 1.0e-3;
  /// The meniscus: the rim, where the droplet's surface curves down to the floor, reflects the
  /// lit surroundings. Its reflectance rises by meniscus_brightness at the outline, falling off
  /// inwards over meniscus_width_m, and by meniscus_lamp_contrast more (or less) on the side
  /// facing (or away from) the lamp; 0 = none.
  double meniscus_brightness = 0.0;
  double meniscus_width_m = 1.5e-4;
  double meniscus_lamp_contrast = 0.5;
  /// Flicker: the light changes from frame to frame by this relative standard deviation.
  double flicker = 0.0;
  /// Uneven light: smooth blotches of the diffuser, their relative standard deviation and
  /// correlation length [m]; 0 = none.
  double uneven_light = 0.0;
  double uneven_light_length_m = 8e-3;
  /// Shot noise: the sensor's electrons per grey level; its variance, signal / gain, adds to
  /// noise_grey². 0 = none (noise_grey alone).
  double electrons_per_grey = 0.0;
};

/// The camera that looks like the paper's: every effect above at the level of a small industrial
/// camera over a lit dish (docs/estimation.md, "The paper camera"; the `paper` profile).
SimCameraSettings paperCameraSettings();

class SimCamera final : public hardware::Camera {
 public:
  /// Throws std::invalid_argument for settings that cannot be rendered.
  /// The scene's obstacles are part of the static background; its objects are drawn at the
  /// positions of PlantState::objects. Without a scene, the state's ball is the rig's red ball.
  SimCamera(const Rig& rig, const SimCameraSettings& settings = SimCameraSettings{}, const Scene& scene = Scene{});

  /// The state the next grab() shows.
  void setScene(const PlantState& state) { scene_ = state; }
  /// Renders the scene set last, stamped with its time.
  bool grab(hardware::Frame& frame) override;
  /// Renders `state` into `image` (CV_8UC3, the rig camera's size; reallocated only when it is
  /// not). Does not allocate otherwise.
  void render(const PlantState& state, cv::Mat& image);

 private:
  /// The most positions an object is drawn at over one exposure.
  static constexpr int kMaxExposureSamples = 8;

  /// Composites the objects over the sharp scene in `inner` widened by the blur radius, blurs
  /// that, and writes `inner` back: there it equals the blur of the whole composited image.
  void renderPatch(const cv::Rect& inner);
  int blurRadius() const { return static_cast<int>(kernel_.size()) - 1; }
  /// An image pixel as an ideal lens would see it: its centre, the map of offsets within it and
  /// how far its corners reach (all in ideal pixels; the pixel itself for an ideal lens).
  struct IdealPixel {
    Vec2 centre = Vec2::Zero();
    Mat2 to_ideal = Mat2::Identity();
    double half_diagonal = 0.0;
  };
  IdealPixel idealPixel(int x, int y) const;
  /// What the droplet does to a pixel at exposure sample k: the fraction it covers, and the
  /// light its highlight and meniscus add there (as a fraction of white).
  void dropletAt(int k, const IdealPixel& pixel, double& coverage, double& added) const;
  /// The droplet outline's preimage (on its ellipse, relative to its centre, in ideal pixels) of
  /// the offset d from that centre; false when d lies beyond the teardrop's narrow end.
  bool preimage(const Vec2& d, Vec2& q) const;
  /// Fraction of a pixel that the disc of centre c and radius r [ideal px] covers.
  double discCoverage(const IdealPixel& pixel, const Vec2& c, double r) const;
  /// The image pixels an object reaches whose ideal box is centre ± half extent, widened by
  /// `margin`, clipped to the image.
  cv::Rect objectBox(const Vec2& centre_px, const Vec2& half_extent_px, int margin) const;
  /// Where the lamp's highlight sits on a droplet of this footprint, in the world [m].
  Vec2 highlightAt(const Footprint& footprint) const;
  /// How many positions an object moving `travel_px` in the exposure is drawn at.
  static int exposureSamples(double travel_px);
  /// How far before the exposure's end sample k is taken, as a share of the exposure.
  double exposureBefore(int k) const;

  Rig rig_;
  SimCameraSettings settings_;
  estimation::CameraModel camera_;
  /// Gaussian weights from the centre outwards.
  std::vector<float> kernel_;
  cv::Mat illumination_;
  /// The lit floor and dish wall, without objects, unblurred (CV_32FC3) and blurred (fixed point).
  cv::Mat scene_sharp_;
  cv::Mat background_;
  /// The frame being composed, fixed point.
  cv::Mat work_;
  cv::Mat patch_buffer_;
  cv::Mat blur_tmp_buffer_;
  cv::Mat blurred_buffer_;
  cv::Mat noise_pool_;
  /// With shot noise: each grey level's noise standard deviation, in pool units (see render()).
  std::array<int, 256> noise_scale_{};
  cv::RNG rng_;
  PlantState scene_;
  std::int64_t frames_ = 0;
  // The objects of the frame being rendered, in ideal pixels: each exposure sample's centres
  // (the teardrop's ellipse centre for the droplet), the outline and the highlight relative to
  // them.
  int samples_ = 1;
  std::array<Vec2, kMaxExposureSamples> droplet_px_{};
  Vec2 droplet_axis_px_ = Vec2::UnitX();
  double droplet_a_px_ = 0.0;
  double droplet_b_px_ = 0.0;
  struct DrawnObject {
    /// In ideal pixels, at the end of the exposure, and how far it moved over the exposure.
    Vec2 px = Vec2::Zero();
    Vec2 travel_px = Vec2::Zero();
    double radius_px = 0.0;
    cv::Vec3f reflectance;
  };
  /// Radius and reflectance of each object the state may hold (index as PlantState::objects).
  std::array<DrawnObject, kMaxObjects> objects_{};
  /// Objects in the scene (0: the state's ball, if any, is the rig's red ball).
  int scene_objects_ = 0;
  int drawn_count_ = 0;
  /// The teardrop's narrowing direction in the image and its taper per pixel of reach.
  Vec2 taper_axis_px_ = Vec2::UnitX();
  double taper_per_px_ = 0.0;
  Vec2 highlight_offset_px_ = Vec2::Zero();
  /// The direction from the droplet towards the lamp in the image.
  Vec2 lamp_direction_px_ = Vec2::UnitX();
};

}  // namespace ferro::sim
