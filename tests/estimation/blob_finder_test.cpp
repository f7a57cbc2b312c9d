// Labelling: 8-connectivity, statistics, the blob limit, and the background surface fit.

#include "ferro/estimation/blob_finder.hpp"

#include <limits>

#include <gtest/gtest.h>

#include "ferro/estimation/background_fit.hpp"

namespace ferro::estimation {
namespace {

TEST(BlobFinderTest, LabelsEightConnectedBlobsWithTheirStatistics) {
  cv::Mat mask = cv::Mat::zeros(20, 30, CV_8U);
  mask(cv::Rect(2, 3, 4, 5)).setTo(1);  // 20 px, centroid (3.5, 5)
  mask.at<unsigned char>(10, 10) = 1;   // diagonal neighbours: one blob
  mask.at<unsigned char>(11, 11) = 1;
  mask(cv::Rect(20, 0, 10, 20)).setTo(1);  // touches the border
  BlobFinder finder(20, 30, 8);
  // In raster order of their first pixel.
  ASSERT_EQ(finder.find(mask), 3);
  EXPECT_EQ(finder.blob(0).area, 200);
  EXPECT_EQ(finder.blob(1).area, 20);
  EXPECT_DOUBLE_EQ(finder.blob(1).cx, 3.5);
  EXPECT_DOUBLE_EQ(finder.blob(1).cy, 5.0);
  EXPECT_EQ(finder.blob(1).x0, 2);
  EXPECT_EQ(finder.blob(1).y1, 7);
  EXPECT_EQ(finder.blob(2).area, 2);
  EXPECT_EQ(finder.labels().at<int>(11, 11), finder.blob(2).label);
  EXPECT_EQ(finder.labels().at<int>(0, 0), 0);
}

TEST(BlobFinderTest, BlobsBeyondTheLimitAreLabelledButNotReported) {
  cv::Mat mask = cv::Mat::zeros(10, 10, CV_8U);
  for (int i = 0; i < 5; ++i) mask.at<unsigned char>(2 * i, 0) = 1;
  BlobFinder finder(10, 10, 3);
  EXPECT_EQ(finder.find(mask), 3);
  EXPECT_EQ(finder.labels().at<int>(8, 0), BlobFinder::kUnreported);
  EXPECT_THROW(finder.find(cv::Mat::zeros(11, 10, CV_8U)), std::invalid_argument);
}

TEST(BackgroundSurfaceTest, FitsAQuadraticLightingAndIgnoresADarkBlobInTheBand) {
  cv::Mat image(60, 80, CV_32F);
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 80; ++x)
      image.at<float>(y, x) = static_cast<float>(200 + 0.3 * x - 0.2 * y - 0.01 * (x - 40) * (x - 40));
  }
  // A dark disc reaching into the band.
  for (int y = 24; y <= 36; ++y) {
    for (int x = 0; x <= 8; ++x) {
      if ((x - 2) * (x - 2) + (y - 30) * (y - 30) <= 36) image.at<float>(y, x) = 20.0f;
    }
  }
  BackgroundSurface surface;
  ASSERT_TRUE(surface.fit(image, 3, 2, 0.1));
  EXPECT_NEAR(surface.at(40, 30), 200 + 0.3 * 40 - 0.2 * 30, 1e-3);
  std::vector<float> row(80);
  surface.row(10, 80, row.data());
  EXPECT_NEAR(row[70], 200 + 0.3 * 70 - 0.2 * 10 - 0.01 * 900, 1e-3);
}

TEST(BackgroundSurfaceTest, PixelsMaskedOutAsNotANumberAreNoSamples) {
  // A dark body covering half of the band, too much for the outlier rejection, masked out.
  cv::Mat image(60, 80, CV_32F);
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 80; ++x) image.at<float>(y, x) = static_cast<float>(200 + 0.3 * x - 0.2 * y);
  }
  cv::Mat masked = image.clone();
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 40; ++x) {
      image.at<float>(y, x) = 20.0f;
      masked.at<float>(y, x) = std::numeric_limits<float>::quiet_NaN();
    }
  }
  BackgroundSurface dark, skipped;
  ASSERT_TRUE(dark.fit(image, 3, 2, 0.1));
  ASSERT_TRUE(skipped.fit(masked, 3, 2, 0.1));
  EXPECT_GT(std::abs(dark.at(60, 30) - (200 + 0.3 * 60 - 0.2 * 30)), 5.0);  // what the tracker met
  EXPECT_NEAR(skipped.at(60, 30), 200 + 0.3 * 60 - 0.2 * 30, 1e-3);
}

}  // namespace
}  // namespace ferro::estimation
