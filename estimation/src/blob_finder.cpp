#include "ferro/estimation/blob_finder.hpp"

#include <algorithm>
#include <stdexcept>

namespace ferro::estimation {

BlobFinder::BlobFinder(int max_rows, int max_cols, int max_blobs)
    : buffer_(max_rows, max_cols, CV_32S),
      stack_(static_cast<std::size_t>(max_rows) * static_cast<std::size_t>(max_cols)),
      blobs_(static_cast<std::size_t>(max_blobs)),
      max_blobs_(max_blobs) {}

int BlobFinder::find(const cv::Mat& mask) {
  if (mask.type() != CV_8U || mask.rows > buffer_.rows || mask.cols > buffer_.cols) {
    throw std::invalid_argument("BlobFinder::find: expected a CV_8U mask within the constructed size");
  }
  const int rows = mask.rows;
  const int cols = mask.cols;
  labels_ = buffer_(cv::Rect(0, 0, cols, rows));
  // Row by row: Mat::setTo allocates a scratch buffer for a region of interest.
  for (int y = 0; y < rows; ++y) std::fill(labels_.ptr<int>(y), labels_.ptr<int>(y) + cols, 0);
  count_ = 0;
  int next_label = 1;
  for (int y = 0; y < rows; ++y) {
    const unsigned char* m = mask.ptr<unsigned char>(y);
    for (int x = 0; x < cols; ++x) {
      if (m[x] == 0 || labels_.at<int>(y, x) != 0) continue;
      const bool reported = count_ < max_blobs_;
      const int label = reported ? next_label++ : kUnreported;
      Blob blob;
      blob.label = label;
      blob.x0 = blob.x1 = x;
      blob.y0 = blob.y1 = y;
      double sum_x = 0.0;
      double sum_y = 0.0;
      // Pixels are labelled when pushed, so each enters the stack once and it cannot overflow.
      std::size_t top = 0;
      stack_[top++] = y * cols + x;
      labels_.at<int>(y, x) = label;
      while (top > 0) {
        const int index = stack_[--top];
        const int py = index / cols;
        const int px = index - py * cols;
        ++blob.area;
        sum_x += px;
        sum_y += py;
        blob.x0 = std::min(blob.x0, px);
        blob.x1 = std::max(blob.x1, px);
        blob.y0 = std::min(blob.y0, py);
        blob.y1 = std::max(blob.y1, py);
        for (int ny = std::max(py - 1, 0); ny <= std::min(py + 1, rows - 1); ++ny) {
          const unsigned char* mrow = mask.ptr<unsigned char>(ny);
          int* lrow = labels_.ptr<int>(ny);
          for (int nx = std::max(px - 1, 0); nx <= std::min(px + 1, cols - 1); ++nx) {
            if (mrow[nx] != 0 && lrow[nx] == 0) {
              lrow[nx] = label;
              stack_[top++] = ny * cols + nx;
            }
          }
        }
      }
      if (!reported) continue;
      blob.cx = sum_x / blob.area;
      blob.cy = sum_y / blob.area;
      blobs_[static_cast<std::size_t>(count_++)] = blob;
    }
  }
  return count_;
}

}  // namespace ferro::estimation
