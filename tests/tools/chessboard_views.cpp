// ferro_chessboard_views DIR [TURN_DEG]: writes the camera registration tests' synthetic views
// (a 9 x 6 board of 4 mm squares through tests/support's known lens, the plane view first,
// turned by TURN_DEG in the image) as view1.png … view15.png, so that `ferro calibrate-camera`
// can be tried, and its accuracy seen, without a camera (docs/bring-up.md).

#include <cstdlib>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "support/pattern_images.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    fmt::print(stderr, "usage: {} DIR [TURN_DEG]\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  char* end = nullptr;
  const double turn_deg = argc == 3 ? std::strtod(argv[2], &end) : 0.0;
  if (argc == 3 && (*end != '\0' || !(turn_deg > -180.0 && turn_deg < 180.0))) {
    fmt::print(stderr, "TURN_DEG: expected a number of degrees in (-180, 180), got '{}'\n", argv[2]);
    return 2;
  }
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  int seed = 1;
  for (const ferro::testing::ChessboardView& view :
       ferro::testing::registrationViews(turn_deg * M_PI / 180.0, ferro::Vec2::Zero())) {
    const std::string file = (dir / fmt::format("view{}.png", seed)).string();
    if (!cv::imwrite(file, ferro::testing::renderChessboard(view, ferro::testing::typicalLens(), 512, 384, seed))) {
      fmt::print(stderr, "{}: cannot write the image\n", file);
      return 1;
    }
    ++seed;
  }
  fmt::print("wrote {} views of a 9x6 board of 4 mm squares to {} (view1.png: the plane view, turned {:g} deg)\n",
             seed - 1, dir.string(), turn_deg);
  return 0;
}
