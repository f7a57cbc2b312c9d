#pragma once
// The droplet and ball tracker (design §6) on 8-bit BGR frames of the rig camera.
//
// Droplet: the rig's droplet channel (red by default), in which the dark ferrofluid stands out
// and a ball of that colour looks like the floor, so a touching ball is neither merged into the
// droplet nor biases it. Around the
// last position, a quadratic background is fitted to the border of a region of interest; each
// pixel's contrast 1 - R / background is, up to noise, the fraction of it the droplet covers
// (the camera's anti-aliasing and blur mix linearly). The blob above a threshold, grown by a
// margin that takes in the partly covered edge, gives the droplet's moments: the centre is the
// contrast-weighted mean, the long axis and the aspect ratio come from the second moments.
// A droplet cut off by the image border is fitted instead by an ellipse through its sub-pixel
// edge points in view.
//
// Ball: its colour channel less a reference channel (for red, R - G), zero on the grey floor and
// the black droplet, weighted the same way.
//
// Positions are found in the recorded image and undone through the camera model: the centre
// point by the lens's inverse, the shape by its local Jacobian, and a cut-off droplet's edge
// points one by one before the ellipse fit. Whole frames are never undistorted.
//
// Objects of a scene (issue 15): each object is found by its colour's score — red R - G, green
// G - max(R, B), blue B - max(R, G), yellow min(R, G) - B (zero on grey and black), white the
// brightness of min(B, G, R) above a background fitted like the droplet's — in a region around
// its last position, and identified by colour and size: the blob of its colour nearest to where
// it was, of at least min_area_fraction of its disc. Objects of one colour that touch merge into
// one blob; each then takes the pixels nearer to its own last centre (in units of its radius)
// than to the others'. An object not found keeps its last position and is searched again in the
// whole frame, nearest to where it was and away from the other objects of its colour, so it
// keeps its identity through a short occlusion. Pixels in which another channel outshines the
// droplet's (objects dark in it) are no part of the droplet. Without a scene the tracker looks
// for one ball of the rig's size and colour.
//
// When a region holds no acceptable blob, the whole frame is searched on block means and the
// region re-centred on what is found. Every buffer is sized in the constructor: track() does
// not allocate.

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "ferro/estimation/background_fit.hpp"
#include "ferro/estimation/blob_finder.hpp"
#include "ferro/estimation/camera_model.hpp"
#include "ferro/estimation/observation.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"

namespace ferro::estimation {

/// How the tracker processes the image, fixed by the camera's optics and the algorithm; what a
/// lab tunes to its lighting and its ball (thresholds, colours, blob sizes, search margins) is in
/// the rig file's `tracker` section (TrackerThresholds). Lengths here are pixels: they follow
/// the blur and the anti-aliased edge, which are a pixel or two wide whatever the scale.
struct TrackerSettings {
  /// Pixels this far around the thresholded blob are weighted too [px]: anti-aliasing and the
  /// camera blur spread the edge over ≈ 2 px on each side of the threshold.
  int mask_margin_px = 3;
  /// Width of the region's border band to which the background is fitted [px].
  int background_band_px = 3;
  /// Refits of the background without the samples further than the rig's
  /// background_outlier_fraction from the previous fit (the droplet, the ball or the dish rim
  /// reaching into the band).
  int background_refits = 2;
  /// The droplet's contrast is measured on blob pixels at least this deep inside it [px].
  int core_depth_px = 2;
  /// A blob within this distance of the image border is cut off by it [px]; edge points this
  /// close to the border are not used for the ellipse fit either.
  int border_margin_px = 2;
  /// The full-frame search runs on means over blocks of this many pixels square, ...
  int acquisition_block_px = 4;
  /// ... and fits the frame's lighting to every this-many-th block in each direction: 1.4k
  /// samples of a smooth surface are plenty for its six coefficients.
  int acquisition_fit_step = 3;
  /// A pixel is an object's when its colour's score exceeds this fraction of full scale
  /// (scene objects but red, which keeps the rig's ball_threshold, and white). Objects under the
  /// rig's light score ≈ 0.4-0.6, the floor and the droplet ≈ 0.
  double colour_threshold = 0.2;
  /// A pixel is a white object's when its darkest channel is brighter than the floor's
  /// background by more than this fraction (white ≈ 0.97 on the 0.82 floor: ≈ 0.18).
  double white_contrast_threshold = 0.08;
  /// A pixel whose brightest other channel exceeds the droplet's channel by more than this
  /// fraction of full scale is an object dark in that channel, not the droplet (grey floor and
  /// black droplet: ≈ 0).
  double droplet_colour_exclusion = 0.15;
  /// A white object is not looked for inside the droplet's footprint grown by this much [px]:
  /// a real droplet's specular highlights (the paper profile's) are as bright as a white object,
  /// and within a few millimetres of one they were taken for it (2.4 mm off, or the object lost).
  double white_droplet_exclusion_px = 2.0;
};

class Tracker {
 public:
  /// The camera model, the expected blob sizes and the thresholds come from the rig; the
  /// regions searched around the droplet and the ball are as large in pixels as the rig's
  /// longest droplet and its ball plus their search margins. Throws std::invalid_argument for
  /// settings that cannot work.
  /// With a scene, every one of its objects is tracked (Observation::objects), each in a region
  /// of its own size plus the ball's search margin; without, one ball of the rig's size and colour
  /// (Observation::ball_found, ball_position).
  explicit Tracker(const Rig& rig, const TrackerSettings& settings = TrackerSettings{}, const Scene& scene = Scene{});

  /// Tracks one CV_8UC3 BGR frame of the rig camera's size, taken at t_s. Throws
  /// std::invalid_argument for another size or type.
  const Observation& track(const cv::Mat& frame, double t_s);
  /// Forgets where things were: the next frame is searched in full.
  void reset();
  /// Where object k (an index of the scene's objects) is expected at first sight [m]: among
  /// objects alike in colour and size, the one nearest to here is taken for it.
  void expectObjectAt(int k, const Vec2& position_m);

  const CameraModel& camera() const { return camera_; }
  const TrackerSettings& settings() const { return settings_; }
  const TrackerThresholds& thresholds() const { return thresholds_; }
  /// Half the side of the square searched around the droplet's and the ball's last position [px].
  int dropletRegionHalfPx() const { return droplet_roi_half_px_; }
  int ballRegionHalfPx() const { return ball_roi_half_px_; }

 private:
  /// Moments and shape of the blob measured in one region, in full-image pixels.
  struct BlobMeasurement {
    /// The centroid in the recorded image, and as an ideal lens would see it.
    Vec2 centre_px = Vec2::Zero();
    Vec2 ideal_centre_px = Vec2::Zero();
    /// Aspect ratio and unit long axis as an ideal lens would see them (ideal pixels).
    double sigma = 1.0;
    Vec2 axis_px = Vec2::UnitX();
    /// Area seen, in expected areas.
    double area_ratio = 0.0;
    /// The region cut the blob: measure again around centre_px.
    bool cut_by_region = false;
  };

  bool findDroplet(const cv::Mat& frame, Vec2 guess_px, BlobMeasurement& out);
  /// The pixel lies within this frame's droplet footprint grown by white_droplet_exclusion_px.
  bool onDroplet(const Vec2& px) const;
  /// What the tracker knows of one object it looks for.
  struct TrackedObject {
    ObjectColour colour = ObjectColour::kRed;
    /// The rig's own ball (no scene): scored in the rig's ball and reference channels.
    bool rig_ball = false;
    double radius_px = 0.0;
    double area_px = 0.0;
    int roi_half_px = 0;
    bool known = false;
    /// Last centre in the recorded image [px].
    Vec2 px = Vec2::Zero();
  };

  bool findObject(const cv::Mat& frame, int k, Vec2 guess_px, BlobMeasurement& out);
  bool measureDroplet(const cv::Mat& frame, const Vec2& guess_px, BlobMeasurement& out);
  bool measureObject(const cv::Mat& frame, int k, const Vec2& guess_px, BlobMeasurement& out);
  /// Object k's colour score of every pixel of `roi` into contrast_, above threshold into
  /// binary_; false when the region holds too little to fit a background to (white).
  bool scoreRegion(const cv::Mat& frame, int k, const cv::Rect& roi);
  /// Clears grown_ where another object of k's colour is nearer, in radii, than k (at own_px).
  void keepOwnPixels(int k, const Vec2& own_px, const cv::Rect& roi, const cv::Rect& box);
  /// An object's colour score of one BGR pixel in grey levels.
  int score(const TrackedObject& o, const unsigned char* bgr) const;
  double threshold(const TrackedObject& o) const;
  /// The frame's block means for the full-frame search, once per frame.
  void prepareCoarse(const cv::Mat& frame);
  bool acquireDroplet(Vec2& guess_px);
  bool acquireObject(int k, Vec2& guess_px);

  /// The square of half-side `half` around p, clipped to the image.
  cv::Rect regionAround(const Vec2& p, int half) const;
  /// The largest blob of binary_ whose area lies within the accepted fractions of `expected`;
  /// -1 when there is none.
  int pickBlob(double expected_area) const;
  /// The blob of binary_ with at least min_area_fraction of `expected_area` nearest to
  /// `guess` (region pixels) and at most max_area_fraction of `max_area`; -1 when none.
  int nearestBlob(const Vec2& guess, double expected_area, double max_area) const;
  /// Sets grown_ over the blob's box widened by the mask margin (clipped to `size`), returns it.
  cv::Rect growBlob(const Blob& blob, cv::Size size);
  /// Sub-pixel points where contrast / core_contrast crosses 1/2 inside `box` of the region
  /// `roi`, away from the image border, as ideal pixels; fills edge_points_, returns how many.
  std::size_t edgePoints(const cv::Rect& roi, const cv::Rect& box, double core_contrast);
  bool cutByRegion(const Blob& blob, const cv::Rect& roi) const;
  /// The ideal-lens centroid of a blob with image centroid `centre_px` and second moments
  /// `covariance` [px²], and the lens's d ideal / d image there.
  Vec2 idealCentroid(const Vec2& centre_px, const Mat2& covariance, Mat2& to_ideal) const;
  bool nearImageBorder(const Blob& blob, const cv::Rect& roi) const;

  TrackerSettings settings_;
  TrackerThresholds thresholds_;
  CameraModel camera_;
  int droplet_roi_half_px_;
  int ball_roi_half_px_;
  /// Channel indices (BGR) of the droplet's channel, the ball's and the ball's reference.
  int droplet_channel_;
  int ball_channel_;
  int ball_reference_channel_;
  double droplet_area_px_;
  double coarse_droplet_area_;
  /// Objects dark in the droplet's channel are in the scene: the droplet's pixels exclude them.
  bool exclude_coloured_ = false;
  /// The scene's objects are reported (Observation::objects), not just the ball.
  bool report_objects_ = false;
  int object_count_ = 0;
  std::array<TrackedObject, kMaxObjects> objects_{};

  // Views of these are sized per region; the buffers are sized for the largest.
  cv::Mat channel_buffer_, contrast_buffer_, binary_buffer_, grown_buffer_, spread_buffer_;
  cv::Mat channel_, contrast_, binary_, grown_, spread_;
  cv::Mat coarse_red_;
  /// Block means of how far another channel outshines the droplet's, over full scale.
  cv::Mat coarse_tint_;
  /// Block means of each colour's score (white: of the darkest channel; the last: the rig
  /// ball's), for those looked for.
  std::array<cv::Mat, 6> coarse_scores_;
  BlobFinder blobs_;
  BackgroundSurface background_;
  std::vector<Vec2> edge_points_;
  bool coarse_ready_ = false;

  bool has_droplet_ = false;
  Vec2 droplet_px_ = Vec2::Zero();
  /// This frame's droplet footprint in the recorded image: its long axis and semi-axes [px].
  Vec2 droplet_axis_px_ = Vec2::UnitX();
  double droplet_a_px_ = 0.0, droplet_b_px_ = 0.0;
  Observation observation_;
};

}  // namespace ferro::estimation
