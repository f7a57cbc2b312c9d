#pragma once
// 8-connected labelling of a binary mask into blobs with their area, centroid and bounding box.
// cv::connectedComponentsWithStats allocates its union-find tables on every call; this labels
// with a flood fill on buffers sized once, so the tracker's per-frame path stays allocation-free.

#include <vector>

#include <opencv2/core.hpp>

namespace ferro::estimation {

struct Blob {
  /// The value of this blob's pixels in BlobFinder::labels().
  int label = 0;
  int area = 0;
  /// Mean pixel coordinates within the mask.
  double cx = 0.0;
  double cy = 0.0;
  /// Inclusive bounding box within the mask.
  int x0 = 0;
  int y0 = 0;
  int x1 = 0;
  int y1 = 0;
};

class BlobFinder {
 public:
  /// Masks of up to max_rows x max_cols; blobs beyond max_blobs are labelled but not reported.
  BlobFinder(int max_rows, int max_cols, int max_blobs);

  /// Labels the non-zero pixels of `mask` (CV_8U, at most the constructed size) and returns the
  /// number of blobs reported.
  int find(const cv::Mat& mask);

  /// Blobs reported by the last find().
  int count() const { return count_; }
  const Blob& blob(int i) const { return blobs_[static_cast<std::size_t>(i)]; }
  /// CV_32S labels of the last mask: 0 where unset, Blob::label inside a reported blob,
  /// kUnreported inside the others.
  const cv::Mat& labels() const { return labels_; }

  static constexpr int kUnreported = -1;

 private:
  cv::Mat buffer_;
  cv::Mat labels_;
  std::vector<int> stack_;
  std::vector<Blob> blobs_;
  int count_ = 0;
  int max_blobs_;
};

}  // namespace ferro::estimation
